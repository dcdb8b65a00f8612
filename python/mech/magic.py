"""The Jupyter cell magic `%%mech`: a cell of mech source run as a script.

Load it with `%load_ext mech`. A cell holds model statements and commands,
exactly as a `.mech` script does; each command's output is printed as the
command line prints it, and the figures the commands write (`plot`,
`poincare … plot`, `sweep … plot`) are displayed inline.

    %%mech [-o NAME] [-i VAR ...]

- `-o NAME` stores the cell's model, a `mech.Model` (with the `-i`
  values set), as NAME in the notebook's namespace.
- `-i VAR ...` sets the parameters or initial values named VAR from the
  Python variables of the same names before the commands run.
"""

from __future__ import annotations

import os
from typing import Any, Dict

from IPython.core.error import UsageError
from IPython.core.magic import Magics, cell_magic, magics_class
from IPython.core.magic_arguments import argument, magic_arguments, parse_argstring
from IPython.display import SVG, Image, display

from . import _native
from . import Model


@magics_class
class MechMagics(Magics):
    """The `%%mech` cell magic."""

    @magic_arguments()
    @argument("-o", "--output", metavar="NAME", help="store the cell's model (a mech.Model) as NAME")
    @argument("-i", "--input", metavar="VAR", nargs="*", default=[], help="set these parameters or initial values from Python variables")
    @cell_magic
    def mech(self, line: str, cell: str) -> None:
        """Runs the cell as a mech script; see the module documentation."""
        args = parse_argstring(self.mech, line)
        values: Dict[str, float] = {}
        for name in args.input:
            if name not in self.shell.user_ns:
                raise UsageError(f"-i {name}: no Python variable `{name}`")
            try:
                values[name] = float(self.shell.user_ns[name])
            except (TypeError, ValueError):
                raise UsageError(f"-i {name}: `{name}` is not a number") from None
        out = _native.run_script(cell, "<cell>", values)
        text = "".join(t if t.endswith("\n") else t + "\n" for t in out["text"] if t)
        if text:
            print(text, end="")
        for path in out["files"]:
            show(path)
        if args.output:
            model = Model(cell, "<cell>")
            model.set(**values)
            self.shell.user_ns[args.output] = model


def show(path: str) -> Any:
    """Displays a written figure inline (SVG, PNG or GIF); other files are left alone."""
    extension = os.path.splitext(path)[1].lower()
    if extension == ".svg":
        display(SVG(filename=path))
    elif extension in (".png", ".gif"):
        display(Image(filename=path))
