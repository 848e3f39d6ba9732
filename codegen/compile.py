"""C generation, compilation and loading of CasADi Functions.

:func:`compile_functions` turns CasADi Functions into C with ``casadi.CodeGenerator``,
compiles the C with the system compiler into one shared library (optionally together with
extra C sources, e.g. the integration driver of ``codegen/c_templates/driver.c``), caches
the library on disk (:mod:`codegen.cache`) and loads every Function back with
``casadi.external``. Only a library that :func:`codegen.cache.verify_entry` has just read
and checked (size, SHA-256 and the HMAC of this user's key) is loaded; any other entry is
rebuilt with one warning line.

The cache key is the caller's structure key, a hash of the serialised Functions, the onboard
and CasADi versions, the compiler (path and ``--version``), the CPU model, the flags, the
extra sources and the files they ``#include "..."`` (e.g. ``c_templates/onboard_eval.h``). The times of the C generation and of the compiler (s) are reported in the
returned :class:`CompiledLibrary` and recorded in the entry's manifest.
Numbers that a study varies must be inputs ``p`` of the Functions, so one library serves a
sweep; anything else in the Functions is structure and changes the key.

Without a compiler (none found, or ``ONBOARD_NO_COMPILER=1``) the Functions are returned as
they are, evaluated by CasADi's virtual machine, with a ``warnings.warn`` once per process.

:func:`compile_system` is the form the integrator uses: ``rhs(t, x, u, p) -> xdot`` and
``outputs(t, x, u, p) -> (y_1, ..., y_m)`` are wrapped into dense ``onboard_rhs``,
``onboard_out`` (all outputs stacked into one vector, each flattened column-major, which
for the builder's column outputs is their C order), optionally the state Jacobian
``jac_onboard_rhs`` (for CVODES), compiled with the driver (and the exponential integrator
``c_templates/etd.c``, a separate translation unit) into one library.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import re
import shutil
import subprocess
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import casadi

from onboard import __version__

from . import cache
from .driver import Driver, status_defines

#: -O3 -march=native: measured 0.078 vs 0.100 (-O3) vs 0.121 (-O2) s per simulated second on
#: the 40-element AMB benchmark (bench/bench_shock.py); the CPU model enters the cache key so
#: a cache shared between machines never serves code built for another processor.
#: No -ffast-math: the driver's divergence checks rely on IEEE NaN/inf semantics.
DEFAULT_FLAGS = ("-O3", "-march=native", "-fPIC", "-shared")
TEMPLATE_DIR = Path(__file__).parent / "c_templates"
DRIVER_SOURCE = TEMPLATE_DIR / "driver.c"
#: the exponential integrator (simulate/exponential.py), its own translation unit
ETD_SOURCE = TEMPLATE_DIR / "etd.c"
RHS_NAME = "onboard_rhs"
OUT_NAME = "onboard_out"

_warned_fallback = False


def find_compiler() -> str | None:
    """The C compiler to use: ``$CC``, else ``cc``, else ``gcc``; None when disabled/absent."""
    if os.environ.get("ONBOARD_NO_COMPILER", "").strip() not in ("", "0"):
        return None
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


@functools.lru_cache(maxsize=8)
def compiler_version(compiler: str) -> str:
    try:
        out = subprocess.run([compiler, "--version"], capture_output=True, text=True, timeout=30)
        return out.stdout.splitlines()[0] if out.stdout else compiler
    except (OSError, subprocess.SubprocessError):
        return compiler


def _warn_fallback(reason: str) -> None:
    global _warned_fallback
    if not _warned_fallback:
        warnings.warn(f"onboard: {reason}; falling back to CasADi's own (slower) evaluation",
                      RuntimeWarning, stacklevel=3)
        _warned_fallback = True


@dataclass
class CompiledLibrary:
    """Loaded Functions and where they came from.

    ``functions`` maps name -> casadi.Function (``casadi.external`` when compiled, else the
    original). ``compile_time`` is the wall time of the compiler in s and ``codegen_time``
    that of the C generation (both 0 on a cache hit). ``driver`` is the
    :class:`driver.Driver` of a library built with the integration driver, else None.
    """

    functions: dict
    compiled: bool
    library: Path | None = None
    key: str = ""
    cache_hit: bool = False
    compile_time: float = 0.0
    codegen_time: float = 0.0
    compiler: str | None = None
    flags: tuple = ()
    manifest: dict = field(default_factory=dict)
    driver: object | None = None


@functools.lru_cache(maxsize=1)
def cpu_identity() -> str:
    """Machine architecture and CPU model (part of the cache key, see DEFAULT_FLAGS)."""
    import platform
    model = ""
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.lower().startswith(("model name", "cpu model", "hardware")):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{platform.machine()} {model or platform.processor()}"


def default_flags() -> tuple:
    """``$ONBOARD_CFLAGS`` (space separated, replaces the defaults) or :data:`DEFAULT_FLAGS`."""
    text = os.environ.get("ONBOARD_CFLAGS", "").strip()
    return tuple(text.split()) if text else DEFAULT_FLAGS


def _function_hash(functions: dict) -> str:
    digest = hashlib.sha256()
    for name in sorted(functions):
        digest.update(name.encode())
        digest.update(functions[name].serialize().encode())
    return digest.hexdigest()


def compile_functions(functions: dict, structure_key: str = "", *, extra_sources=(),
                      defines: dict | None = None, flags=None, generate_jacobians=(),
                      load_driver: bool = False) -> CompiledLibrary:
    """Generate C for ``functions`` (name -> casadi.Function), compile, cache and load.

    Parameters
    ----------
    functions : dict
        name -> casadi.Function; each Function is generated under its own ``name()``, which
        must equal the key.
    structure_key : str
        The caller's description of the structure (e.g. the model structure hash).
    extra_sources : sequence of path
        C files compiled into the same library (their content enters the key).
    defines : dict
        ``-D`` macros for the compilation (enter the key).
    flags : sequence of str
        Compiler flags; default :func:`default_flags` (recorded in the manifest).
    generate_jacobians : sequence of str
        Names of functions whose ``jacobian()`` is generated as well (``jac_<name>``), so that
        ``casadi.external`` offers derivatives (CVODES uses them).
    load_driver : bool
        The library holds ``c_templates/driver.c``: load it as a :class:`driver.Driver`.
    """
    for name, function in functions.items():
        if function.name() != name:
            raise ValueError(f"function {function.name()!r} registered under name {name!r}")
    compiler = find_compiler()
    if compiler is None:
        _warn_fallback("no C compiler (or ONBOARD_NO_COMPILER=1)")
        return CompiledLibrary(functions=dict(functions), compiled=False)
    build = _Build(functions, structure_key, compiler, tuple(flags or default_flags()),
                   dict(defines or {}), [Path(s) for s in extra_sources],
                   sorted(generate_jacobians))
    root = cache.cache_root()
    final = cache.entry_dir(build.key, root)
    manifest, problem = cache.verify_entry(final)
    if problem is not None:
        cache.warn_rebuild(final, problem)
    cache_hit = manifest is not None
    if not cache_hit:
        final, manifest = build.run(root)
    library = final / cache.LIBRARY_NAME
    loaded = {name: casadi.external(name, str(library)) for name in functions}
    return CompiledLibrary(functions=loaded, compiled=True, library=library, key=build.key,
                           cache_hit=cache_hit, compile_time=build.compile_time,
                           codegen_time=build.codegen_time, compiler=compiler,
                           flags=build.flags, manifest=manifest,
                           driver=Driver(ctypes.CDLL(str(library))) if load_driver else None)


def _die_with_parent() -> None:
    """In the compiler's process, before exec (Linux): have the kernel send it SIGKILL when
    onboard dies, whatever kills onboard (SIGKILL included). A signal that onboard handles
    (Ctrl-C, SIGTERM: onboard.cli, simulate.interrupt) raises KeyboardInterrupt in the
    wait of ``subprocess.run``, which kills the compiler itself; :meth:`_Build.run`'s
    ``finally`` then removes the build directory. Elsewhere this does nothing."""
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, 9)             # PR_SET_PDEATHSIG = 1, SIGKILL = 9
    except (OSError, AttributeError):
        pass


_LOCAL_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"/]+)"', re.MULTILINE)


def local_includes(sources) -> list:
    """Paths of the files that ``#include "name"`` lines of ``sources`` name, looked up next
    to each source (recursively, each once, in order of appearance)."""
    found, pending = {}, [Path(s) for s in sources]
    while pending:
        source = pending.pop(0)
        for name in _LOCAL_INCLUDE.findall(source.read_text()):
            path = source.parent / name
            if path.is_file() and path not in found:
                found[path] = None
                pending.append(path)
    return list(found)


@dataclass
class _Build:
    """What one library is built from, its cache key, and the build itself (times in s)."""

    functions: dict
    structure_key: str
    compiler: str
    flags: tuple
    defines: dict
    extra_sources: list
    jacobians: list
    codegen_time: float = 0.0
    compile_time: float = 0.0

    @property
    def key(self) -> str:
        return cache.make_key({
            "structure": self.structure_key,
            "functions": _function_hash(self.functions),
            "jacobians": self.jacobians,
            "onboard": __version__,
            "casadi": casadi.__version__,
            "compiler": [self.compiler, compiler_version(self.compiler)],
            "cpu": cpu_identity(),
            "flags": self.flags,
            "defines": self.defines,
            "sources": [hashlib.sha256(s.read_bytes()).hexdigest() for s in self.extra_sources],
            "includes": {path.name: hashlib.sha256(path.read_bytes()).hexdigest()
                         for path in self.local_includes},
        })

    @property
    def local_includes(self) -> list:
        """The files named by ``#include "name"`` in the extra sources (next to them, e.g.
        ``c_templates/onboard_eval.h``): copied into the build and part of the key."""
        return local_includes(self.extra_sources)

    def run(self, root: Path) -> tuple[Path, dict]:
        """Generate, compile and publish into the cache; returns (entry, manifest)."""
        key = self.key
        directory = cache.new_build_dir(key, root)
        try:
            command = self._generate(directory)
            start = time.perf_counter()
            result = subprocess.run(command, capture_output=True, text=True,
                                    preexec_fn=_die_with_parent)
            self.compile_time = time.perf_counter() - start
            if result.returncode != 0:
                raise RuntimeError("C compilation failed: " + " ".join(command) + "\n"
                                   + result.stderr[-4000:])
            cache.write_manifest(directory, {
                "key": key, "structure_key": self.structure_key,
                "functions": sorted(self.functions),
                "onboard_version": __version__, "casadi_version": casadi.__version__,
                "compiler": self.compiler, "compiler_version": compiler_version(self.compiler),
                "flags": list(self.flags), "defines": self.defines, "command": command,
                "codegen_time_s": self.codegen_time, "compile_time_s": self.compile_time,
            }, key)
            return cache.publish(directory, key, root)
        finally:
            if directory.exists():
                shutil.rmtree(directory, ignore_errors=True)

    def _generate(self, directory: Path) -> list:
        """Write the C of the Functions (and copy the extra sources) into ``directory``;
        returns the compiler command."""
        start = time.perf_counter()
        generator = casadi.CodeGenerator("functions.c", {"with_header": False})
        for name in self.functions:
            generator.add(self.functions[name])
            if name in self.jacobians:
                generator.add(self.functions[name].jacobian())
        generator.generate(str(directory) + os.sep)
        self.codegen_time = time.perf_counter() - start
        sources = [directory / "functions.c"]
        for extra in self.extra_sources:
            shutil.copy(extra, directory / extra.name)
            sources.append(directory / extra.name)
        for header in self.local_includes:
            shutil.copy(header, directory / header.name)
        return [self.compiler, *self.flags, *[f"-D{k}={v}" for k, v in self.defines.items()],
                "-o", str(directory / cache.LIBRARY_NAME), *map(str, sources), "-lm"]


# --------------------------------------------------------------------------- system form
@dataclass
class SystemFunctions:
    """The dense wrappers the integrator drives, and the layout of the stacked outputs.

    ``output_layout`` is a list of (name, shape) in the order of ``outputs``; the stacked
    vector holds each output flattened column-major (CasADi's order).
    """

    rhs: casadi.Function
    out: casadi.Function
    nx: int
    nu: int
    np: int
    ny: int
    output_layout: list


def _wrap(function: casadi.Function, name: str, stack: bool) -> casadi.Function:
    if function.n_in() != 4:
        raise ValueError(f"{function.name()} must take (t, x, u, p); it has {function.n_in()} inputs")
    inputs = function.sx_in() if function.is_a("SXFunction") else function.mx_in()
    results = function.call(inputs)
    if stack:
        pieces = [casadi.vec(casadi.densify(r)) for r in results]
        outs = [casadi.vertcat(*pieces) if pieces else casadi.DM.zeros(0, 1)]
        if not pieces:
            outs = [casadi.SX.zeros(0, 1) if function.is_a("SXFunction") else casadi.MX.zeros(0, 1)]
    else:
        outs = [casadi.densify(results[0])]
    names = (["t", "x", "u", "p"], ["xdot" if not stack else "y"])
    try:  # common-subexpression elimination: 2266 -> 2020 instructions on the benchmark rhs
        return casadi.Function(name, inputs, outs, *names, {"cse": True})
    except RuntimeError:  # pragma: no cover - CasADi without the option
        return casadi.Function(name, inputs, outs, *names)


def system_functions(rhs: casadi.Function, outputs: casadi.Function | None) -> SystemFunctions:
    """Dense wrappers ``onboard_rhs`` and ``onboard_out`` of the caller's Functions."""
    wrapped_rhs = _wrap(rhs, RHS_NAME, stack=False)
    nx = rhs.size1_in(1)
    if rhs.size_out(0) != (nx, 1):
        raise ValueError(f"rhs output has shape {rhs.size_out(0)}, expected ({nx}, 1)")
    if outputs is None:
        inputs = wrapped_rhs.sx_in() if wrapped_rhs.is_a("SXFunction") else wrapped_rhs.mx_in()
        zero = casadi.SX.zeros(0, 1) if wrapped_rhs.is_a("SXFunction") else casadi.MX.zeros(0, 1)
        wrapped_out = casadi.Function(OUT_NAME, inputs, [zero], ["t", "x", "u", "p"], ["y"])
        layout = []
    else:
        wrapped_out = _wrap(outputs, OUT_NAME, stack=True)
        layout = [(outputs.name_out(i), outputs.size_out(i)) for i in range(outputs.n_out())]
    return SystemFunctions(rhs=wrapped_rhs, out=wrapped_out, nx=nx, nu=rhs.numel_in(2),
                           np=rhs.numel_in(3), ny=wrapped_out.numel_out(0), output_layout=layout)


def state_jacobian_function(rhs: casadi.Function) -> casadi.Function:
    """``jac_onboard_rhs`` in CasADi's full-Jacobian signature, with d xdot / dx only.

    The blocks with respect to t, u and p are declared structurally zero: the function serves
    the Newton iterations of CVODES, which need d xdot / dx alone, and the full Jacobian of a
    rotor model with respect to its design parameters is ~2x larger in code and compile time
    for nothing. It must not be used for parameter sensitivities.
    """
    symbolic = casadi.SX if rhs.is_a("SXFunction") else casadi.MX
    inputs = rhs.sx_in() if rhs.is_a("SXFunction") else rhs.mx_in()
    xdot = rhs.call(inputs)[0]
    nx = rhs.size1_in(1)
    jac_x = casadi.jacobian(xdot, inputs[1])
    out_xdot = symbolic(casadi.Sparsity(nx, 1))
    zeros = [symbolic(casadi.Sparsity(nx, rhs.numel_in(i))) for i in (0, 2, 3)]
    return casadi.Function(
        "jac_" + rhs.name(), [*inputs, out_xdot], [zeros[0], jac_x, zeros[1], zeros[2]],
        ["t", "x", "u", "p", "out_xdot"], ["jac_xdot_t", "jac_xdot_x", "jac_xdot_u", "jac_xdot_p"])


def compile_system(rhs: casadi.Function, outputs: casadi.Function | None = None,
                   structure_key: str = "", *, flags=None, jacobian: bool = False):
    """Compile ``rhs`` and ``outputs`` with the integration driver into one library.

    ``jacobian=True`` adds ``jac_onboard_rhs`` (:func:`state_jacobian_function`), which
    ``casadi.external`` picks up as the derivative of ``onboard_rhs`` (CVODES needs it).
    Returns ``(SystemFunctions, CompiledLibrary)``; ``CompiledLibrary.driver`` is the
    :class:`driver.Driver` of ``c_templates/driver.c``, or the library is uncompiled
    (``compiled=False``, ``driver`` None) when no compiler is available.
    """
    system = system_functions(rhs, outputs)
    functions = {RHS_NAME: system.rhs, OUT_NAME: system.out}
    if jacobian:
        functions["jac_" + RHS_NAME] = state_jacobian_function(system.rhs)
    library = compile_functions(
        functions, structure_key,
        extra_sources=[DRIVER_SOURCE, ETD_SOURCE],
        defines={"ONBOARD_RHS": RHS_NAME, "ONBOARD_OUT": OUT_NAME, **status_defines()},
        flags=flags, load_driver=True)
    return system, library
