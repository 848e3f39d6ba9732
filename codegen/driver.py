"""Python side of the C integration driver (``c_templates/driver.c``).

:class:`Status` is the one table of stop codes: the compiled driver receives the numbers as
``-DONBOARD_ST_*`` macros (:func:`status_defines`), and the Python fallback and CVODES
report the same codes without a compiler. :class:`Call` mirrors the C ``onboard_call_t``
field by field: one struct pointer per call of ``onboard_integrate``. Everything else the
Python side needs of the C (method codes, the state buffer layout) is read from the loaded
library by :class:`Driver`, once, when the library is loaded. :class:`EtdOperator` and
:class:`EtdDriver` are the same for the exponential integrator of ``c_templates/etd.c``
(compiled into the same library, its own translation unit).
"""

from __future__ import annotations

import ctypes
import enum

import numpy as np

_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


class Status(enum.IntEnum):
    """Why a chunk stopped (0: it did not)."""

    OK = 0
    NONFINITE = 1
    LIMIT = 2
    HMIN = 3
    MAXSTEPS = 4
    EVAL = 5

    @property
    def text(self) -> str:
        return _STATUS_TEXT[self]


_STATUS_TEXT = {Status.OK: "ok", Status.NONFINITE: "non-finite state",
                Status.LIMIT: "state beyond its limit", Status.HMIN: "step size below h_min",
                Status.MAXSTEPS: "too many steps in one chunk",
                Status.EVAL: "evaluation of rhs or outputs failed"}


def status_defines() -> dict:
    """``{"ONBOARD_ST_<NAME>": code}``: the compiler macros of the status codes."""
    return {f"ONBOARD_ST_{status.name}": int(status) for status in Status}


class Call(ctypes.Structure):
    """``onboard_call_t`` of driver.c (same fields, same order; units SI, times in s)."""

    _fields_ = [
        ("method", ctypes.c_int), ("nx", ctypes.c_int), ("nu", ctypes.c_int),
        ("ny", ctypes.c_int),
        ("p", _DOUBLE_P),
        ("n_table", ctypes.c_int), ("t_table", _DOUBLE_P), ("u_table", _DOUBLE_P),
        ("n_out", ctypes.c_int), ("t_out", _DOUBLE_P),
        ("rtol", ctypes.c_double), ("atol", _DOUBLE_P),
        ("h_fixed", ctypes.c_double), ("h_min", ctypes.c_double), ("h_max", ctypes.c_double),
        ("max_steps", ctypes.c_long),
        ("x_limit", _DOUBLE_P),
        ("state", _DOUBLE_P),
        ("x_out", _DOUBLE_P), ("y_out", _DOUBLE_P),
        ("n_done", ctypes.c_long), ("n_steps", ctypes.c_long), ("n_rejected", ctypes.c_long),
        ("n_rhs", ctypes.c_long),
        ("bad_component", ctypes.c_int), ("t_bad", ctypes.c_double),
    ]


def pointer(array: np.ndarray):
    """``double*`` to a C-contiguous float64 array (the caller keeps the array alive)."""
    return array.ctypes.data_as(_DOUBLE_P)


class Driver:
    """The driver functions of a loaded library, with the method codes it reports.

    Raises RuntimeError when the library's ``onboard_call_t`` is not :class:`Call` (a
    library built from another driver.c)."""

    def __init__(self, library: ctypes.CDLL):
        self.library = library
        library.onboard_call_size.restype = ctypes.c_long
        library.onboard_call_size.argtypes = []
        size = library.onboard_call_size()
        if size != ctypes.sizeof(Call):
            raise RuntimeError(f"driver library {library._name}: onboard_call_t has {size} "
                               f"bytes, codegen.driver.Call {ctypes.sizeof(Call)}")
        library.onboard_method_name.restype = ctypes.c_char_p
        library.onboard_method_name.argtypes = [ctypes.c_int]
        self.method_codes = {}
        while (name := library.onboard_method_name(len(self.method_codes))) is not None:
            self.method_codes[name.decode()] = len(self.method_codes)
        library.onboard_state_size.restype = ctypes.c_int
        library.onboard_state_size.argtypes = [ctypes.c_int]
        library.onboard_state_init.restype = None
        library.onboard_state_init.argtypes = [_DOUBLE_P, ctypes.c_int, ctypes.c_double,
                                               _DOUBLE_P]
        library.onboard_state_read.restype = ctypes.c_double
        library.onboard_state_read.argtypes = [_DOUBLE_P, ctypes.c_int, _DOUBLE_P]
        library.onboard_integrate.restype = ctypes.c_int
        library.onboard_integrate.argtypes = [ctypes.POINTER(Call)]
        #: the exponential integrator of c_templates/etd.c (None in a library without it)
        self.etd = EtdDriver(library) if hasattr(library, "onboard_etd_integrate") else None

    def new_state(self, t0: float, x0: np.ndarray) -> np.ndarray:
        """A fresh driver state buffer at time ``t0`` (s) and state ``x0``."""
        x0 = np.ascontiguousarray(x0, dtype=float)
        state = np.zeros(self.library.onboard_state_size(x0.size))
        self.library.onboard_state_init(pointer(state), x0.size, float(t0), pointer(x0))
        return state

    def read_state(self, state: np.ndarray, nx: int) -> tuple[float, np.ndarray]:
        """(time in s, state) held by a driver state buffer."""
        x = np.zeros(nx)
        t = self.library.onboard_state_read(pointer(state), nx, pointer(x))
        return float(t), x

    def integrate(self, call: Call) -> Status:
        """One call of ``onboard_integrate``; the results are in ``call``."""
        return Status(self.library.onboard_integrate(ctypes.byref(call)))


class EtdOperator(ctypes.Structure):
    """``etd_operator_t`` of ``c_templates/etd.c``: the block-diagonal linear part B in the
    coordinates z = T^-1 x (packed block matrices; T NULL: z = x), the pointers to the phi-function matrices of each step-size level
    (NULL: not computed yet), the output indices of a call, and the level it is missing."""

    _fields_ = [
        ("nx", ctypes.c_int), ("n_blocks", ctypes.c_int),
        ("index", ctypes.POINTER(ctypes.c_int)),
        ("block_start", ctypes.POINTER(ctypes.c_int)),
        ("matrix_start", ctypes.POINTER(ctypes.c_int)),
        ("block_doubles", ctypes.c_int),
        ("A", _DOUBLE_P), ("T", _DOUBLE_P), ("Tinv", _DOUBLE_P),
        ("l_min", ctypes.c_int),
        ("level", ctypes.POINTER(_DOUBLE_P)),
        ("out_index", ctypes.POINTER(ctypes.c_longlong)),
        ("need_level", ctypes.c_int),
        ("small_blocks", ctypes.c_int),
    ]


class EtdDriver:
    """The exponential driver of a library (``c_templates/etd.c``), or None-like when the
    library predates it: ``fine`` / ``coarse`` are its finest and coarsest levels (step
    H 2^-fine and H 2^coarse for the output spacing H)."""

    def __init__(self, library: ctypes.CDLL):
        self.library = library
        library.onboard_etd_call_size.restype = ctypes.c_long
        if library.onboard_etd_call_size() != ctypes.sizeof(Call):
            raise RuntimeError(f"driver library {library._name}: etd.c's call struct has "
                               f"{library.onboard_etd_call_size()} bytes, Call "
                               f"{ctypes.sizeof(Call)}")
        for name in ("onboard_etd_levels", "onboard_etd_fine", "onboard_etd_coarse",
                     "onboard_etd_state_size"):
            getattr(library, name).restype = ctypes.c_int
        library.onboard_etd_state_size.argtypes = [ctypes.c_int]
        self.levels = library.onboard_etd_levels()
        self.fine = library.onboard_etd_fine()
        self.coarse = library.onboard_etd_coarse()
        library.onboard_etd_state_init.restype = None
        library.onboard_etd_state_init.argtypes = [_DOUBLE_P, ctypes.c_int, ctypes.c_double,
                                                   _DOUBLE_P, _DOUBLE_P, ctypes.c_double,
                                                   ctypes.c_int]
        library.onboard_etd_state_read.restype = ctypes.c_double
        library.onboard_etd_state_read.argtypes = [_DOUBLE_P, ctypes.c_int, _DOUBLE_P]
        library.onboard_etd_integrate.restype = ctypes.c_int
        library.onboard_etd_integrate.argtypes = [ctypes.POINTER(Call),
                                                  ctypes.POINTER(EtdOperator)]

    def new_state(self, t0: float, z0: np.ndarray, x0: np.ndarray, spacing: float,
                  level: int) -> np.ndarray:
        """A fresh state buffer at ``t0`` (s), ``x0`` (``z0`` = T^-1 x0), output spacing
        ``spacing`` (s) and first step level ``level`` (step spacing 2^-level)."""
        x0 = np.ascontiguousarray(x0, dtype=float)
        z0 = np.ascontiguousarray(z0, dtype=float)
        state = np.zeros(self.library.onboard_etd_state_size(x0.size))
        self.library.onboard_etd_state_init(pointer(state), x0.size, float(t0), pointer(z0),
                                            pointer(x0), float(spacing), int(level))
        return state

    def read_state(self, state: np.ndarray, nx: int) -> tuple[float, np.ndarray]:
        x = np.zeros(nx)
        t = self.library.onboard_etd_state_read(pointer(state), nx, pointer(x))
        return float(t), x

    def integrate(self, call: Call, operator: EtdOperator) -> Status:
        return Status(self.library.onboard_etd_integrate(ctypes.byref(call),
                                                         ctypes.byref(operator)))
