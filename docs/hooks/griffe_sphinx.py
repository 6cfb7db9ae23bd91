r"""A griffe extension: render the package's Sphinx-flavoured docstrings as Markdown.

The docstrings are Google style, with a few reST habits that mkdocstrings would otherwise print
literally. Before griffe parses a docstring this rewrites:

* ``Example:`` section headers to ``Examples:`` (griffe's Google parser only knows the plural
  and would render the singular as an admonition, turning ``>>>`` lines into quotes);
* cross-reference roles ``:func:`~pkg.name```, ``:class:``, ``:meth:``, ``:attr:``,
  ``:data:``, ``:mod:``, ``:exc:`` to inline code `` `name` ``;
* ``:math:`x``` to ``\(x\)`` and an indented ``.. math::`` block to ``\[ … \]``, which
  pymdownx.arithmatex and the vendored KaTeX render.

Configured in ``mkdocs.yml`` (``handlers.python.options.extensions``).
"""

from __future__ import annotations

import re
import textwrap
from typing import Any

import griffe

_SECTION = re.compile(r"^(?P<indent>[ \t]*)Example:[ \t]*$", re.MULTILINE)
_ROLE = re.compile(r":(?:func|class|meth|attr|data|mod|exc|obj):`~?(?P<target>[^`]+)`")
_MATH_ROLE = re.compile(r":math:`(?P<tex>[^`]+)`")
_MATH_BLOCK = re.compile(
    r"^(?P<indent>[ \t]*)\.\. math::[ \t]*\n(?P<body>(?:(?:(?P=indent)[ \t]+.*)?\n)+)",
    re.MULTILINE,
)


def _short(target: str) -> str:
    # ``~pkg.mod.name`` shows ``name`` in Sphinx; show the last component for dotted paths.
    return target.rsplit(".", 1)[-1] if "." in target and not target.endswith(")") else target


def _math_block(match: re.Match[str]) -> str:
    indent = match.group("indent")
    body = textwrap.dedent(match.group("body")).strip("\n")
    return f"{indent}\\[\n{textwrap.indent(body, indent)}\n{indent}\\]\n\n"


def to_markdown(text: str) -> str:
    """Rewrite the reST habits of one docstring (see the module docstring)."""
    text = _SECTION.sub(r"\g<indent>Examples:", text)
    text = _MATH_BLOCK.sub(_math_block, text)
    text = _MATH_ROLE.sub(lambda m: f"\\({m.group('tex')}\\)", text)
    return _ROLE.sub(lambda m: f"`{_short(m.group('target'))}`", text)


class SphinxToMarkdown(griffe.Extension):
    """Apply :func:`to_markdown` to every docstring griffe loads."""

    def on_instance(self, *, node: Any, obj: griffe.Object, agent: Any, **kwargs: Any) -> None:
        """Rewrite the object's docstring before it is parsed."""
        if obj.docstring is not None:
            obj.docstring.value = to_markdown(obj.docstring.value)
