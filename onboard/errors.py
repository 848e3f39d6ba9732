"""The one error type for bad input, shared by every loader of the toolkit.

It belongs to no layer: every layer (derivation, codegen, simulate, design, validation) and
the command line import it from here (tests/test_layering.py).

A message is always one line: the file, the field, the value that was found and what was
expected, e.g.::

    examples/rig/model.toml: amb.DE.air_gap = -0.4 mm: expected a positive length
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad user input: a wrong model, scenario, design-problem or accelerogram file.

    Parameters
    ----------
    file : str or path-like or None
        The file the input came from (None for inputs built in Python).
    field : str
        Dotted path of the field, e.g. ``"amb.DE.bias_current"``.
    value : object
        The value found (``"<missing>"`` when absent).
    expected : str
        What was expected, in words, e.g. ``"a current in A, e.g. '1 A'"``.
    """

    def __init__(self, file, field: str, value, expected: str):
        self.file = None if file is None else str(file)
        self.field = field
        self.value = value
        self.expected = expected
        super().__init__(self._format())

    def _format(self) -> str:
        where = self.file if self.file else "<input>"
        shown = self.value if isinstance(self.value, str) else repr(self.value)
        shown = " ".join(str(shown).split())  # always a single line
        if len(shown) > 80:
            shown = shown[:77] + "..."
        return f"{where}: {self.field} = {shown}: expected {self.expected}"
