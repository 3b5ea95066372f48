"""Read a dataclass's attribute docstrings ("Pull starts [s].") as (description, unit) pairs.

Lets a parameter dataclass be the single source of its FMU variables' names, defaults,
descriptions and units.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import re
import textwrap

_UNIT = re.compile(r"\[([^\]]+)\]")


def field_docs(cls) -> dict[str, tuple[str, str]]:
    """{field: (description, unit)}; the unit is the first [...] in the docstring, '1' if none."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body
    docs = {}
    for statement, following in zip(body, body[1:]):
        if (isinstance(statement, ast.AnnAssign) and isinstance(statement.target, ast.Name)
                and isinstance(following, ast.Expr) and isinstance(following.value, ast.Constant)
                and isinstance(following.value.value, str)):
            text = " ".join(following.value.value.split())
            match = _UNIT.search(text)
            docs[statement.target.id] = (text, match.group(1) if match else "1")
    missing = [f.name for f in dataclasses.fields(cls) if f.name not in docs]
    if missing:
        raise ValueError(f"{cls.__name__}: fields without a docstring: {missing}")
    return docs
