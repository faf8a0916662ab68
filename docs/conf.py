"""Sphinx configuration of the lipm-push-env documentation.

Build: ``make docs`` (``sphinx-build -W --keep-going -n docs docs/_build/html``): warnings are
errors and every cross-reference into the package is checked (``tests/test_docs.py`` runs it).

- The API pages are generated at each build (:func:`write_api_pages`): one page per module of the
  package, found by walking it, so a new module gets its page without any edit here. (Not
  autosummary's recursive tables: their summary cells resolve a module's short references, as
  ``:class:`EpisodeResult```, on the parent's page, where they do not resolve.)
- Docstrings are reStructuredText; sphinx.ext.napoleon's Google style reads their ``Args:`` and
  ``Attributes:`` sections (:func:`google_sections`: not for the one-line docstrings of data and
  attributes, which napoleon as an extension would also parse).
- A docstring written in Markdown, Gymnasium's style (``## `` sections, pipe tables, as
  ``LipmPushEnv``'s), is parsed with MyST instead (:func:`markdown_docstring`), so ``help()`` and
  the site read the same text.
- The committed results' READMEs and reports become pages (:func:`copy_committed`), and the
  quick start's option tables are read from the ``lipm-push`` parsers (:class:`CommandOptions`).
"""

from __future__ import annotations

import argparse
import ast
import importlib
import inspect
import pkgutil
import re
import shutil
import sys
from pathlib import Path

from docutils import nodes
from docutils.utils import new_document
from sphinx import addnodes
from sphinx.ext import napoleon
from sphinx.pycode import ModuleAnalyzer
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.util.docutils import SphinxDirective

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))

import lipm_push_env  # noqa: E402

PACKAGE = "lipm_push_env"
API_DIR = DOCS / "api"

project = "lipm-push-env"
author = "the lipm-push-env authors"
copyright = "the lipm-push-env authors"
release = version = lipm_push_env.__version__

extensions = [
    "sphinx.ext.autodoc",
    "myst_parser",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]

html_theme = "furo"
html_title = f"lipm-push-env {release}"

# -- MyST (the Markdown pages and the Markdown docstrings) ------------------------------------

myst_enable_extensions = ["colon_fence", "dollarmath"]
myst_heading_anchors = 4

# -- autodoc -------------------------------------------------------------------------------

autodoc_default_options = {
    "members": True,
    "undoc-members": True,
    "show-inheritance": True,
    # a package's __all__ names what it re-exports; each object is documented where it is defined
    "ignore-module-all": True,
}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_format = "short"
autodoc_preserve_defaults = True
autoclass_content = "class"
# Gymnasium's docstrings of Env.reset, step and render speak of its own attributes; LipmPushEnv's
# class docstring is the reference for them.
autodoc_inherit_docstrings = False

NAPOLEON = napoleon.Config(
    napoleon_google_docstring=True, napoleon_numpy_docstring=False, napoleon_use_rtype=False, napoleon_use_ivar=True,
)
"""sphinx.ext.napoleon's settings: Google style (``Args:``, ``Returns:``), see :func:`google_sections`;
an ``Attributes:`` section is a field list of the class (autodoc documents the attributes
themselves)."""

# -- references: nitpicky, with the packages outside the project ignored -------------------

nitpicky = True
EXTERNAL = (
    # third-party packages
    "numpy", "np", "mujoco", "gymnasium", "gym", "torch", "stable_baselines3", "rl_zoo3", "matplotlib",
    "yaml", "ray", "rliable", "pandas", "scipy", "imageio", "tqdm", "rich", "tensorboard",
    # the standard library
    "typing", "typing_extensions", "collections", "abc", "enum", "dataclasses", "pathlib", "Path",
    "argparse", "io", "os", "sys", "math", "platform", "cProfile", "pstats", "subprocess", "concurrent",
    "multiprocessing", "types", "json", "csv", "random", "signal", "threading", "time", "datetime",
    "contextlib", "functools", "itertools", "logging", "tempfile", "shutil", "inspect",
)
"""Top-level names of what has no object inventory here (intersphinx needs the network): references
into them are not checked. Every reference into lipm_push_env is."""
nitpick_ignore_regex = [(r"py:.*", rf"(?:{'|'.join(re.escape(name) for name in EXTERNAL)})(?:\..+)?")]


# -- the API pages -------------------------------------------------------------------------


def package_modules(package: str = PACKAGE) -> list[str]:
    """Every module of the package, the package first, each subpackage before its modules."""
    root = importlib.import_module(package)
    names = [package] + [info.name for info in pkgutil.walk_packages(root.__path__, package + ".")]
    return sorted(names, key=lambda name: name.split("."))


def undocumented_data(module: str) -> list[str]:
    """Public names the module assigns at its top level without a docstring: autodoc lists only
    documented data, and references to these must resolve too."""
    analyzer = ModuleAnalyzer.for_module(module)
    documented = {name for (scope, name) in analyzer.find_attr_docs() if scope == ""}
    names = []
    for node in ast.parse(analyzer.code).body:
        targets = node.targets if isinstance(node, ast.Assign) else [node.target] if isinstance(node, ast.AnnAssign) else []
        for target in targets:
            for t in target.elts if isinstance(target, ast.Tuple) else [target]:
                if isinstance(t, ast.Name) and not t.id.startswith("_") and t.id not in documented and t.id not in names:
                    names.append(t.id)
    return names


def _title(text: str) -> list[str]:
    text = text.replace("_", r"\_")
    return [text, "=" * len(text), ""]


def api_page(module: str, modules: list[str]) -> str:
    """The reStructuredText of one module's page: its docstring and members, then its submodules."""
    children = [m for m in modules if m.rpartition(".")[0] == module]
    lines = _title(module) + [f".. automodule:: {module}", ""]
    for name in undocumented_data(module):
        lines += [f".. autodata:: {module}.{name}", ""]
        UNDOCUMENTED.add(f"{module}.{name}")
    if children:
        lines += [".. rubric:: Modules", "", ".. toctree::", "   :maxdepth: 1", ""]
        lines += [f"   {child}" for child in children] + [""]
    return "\n".join(lines)


UNDOCUMENTED: set[str] = set()
"""The full names of :func:`undocumented_data` of every module, filled by :func:`write_api_pages`."""


def write_api_pages(app) -> None:
    """builder-inited: ``docs/api/<module>.rst`` for every module, written anew at each build (a
    page of a module that was moved or removed must not outlive it)."""
    modules = package_modules()
    shutil.rmtree(API_DIR, ignore_errors=True)
    API_DIR.mkdir()
    for module in modules:
        text = api_page(module, modules)
        (API_DIR / f"{module}.rst").write_text(text, encoding="utf-8")


# -- the committed results -----------------------------------------------------------------

COMMITTED = {"results": ROOT / "results", "policies": ROOT / PACKAGE / "policies"}
"""The folders whose Markdown files the site carries as pages (``docs/results/``, ``docs/policies/``
copied from them at each build): the committed results' READMEs and reports, with the files they
link to, and the shipped policies' READMEs."""


def copy_committed(app) -> None:
    """builder-inited: copy each of :data:`COMMITTED` into the docs, Markdown and what it links to
    (figures, CSV and JSON files, scripts; the policies' weights stay out). A copied page without
    a title of its own gets its path as title."""
    for name, source in COMMITTED.items():
        target = DOCS / name
        shutil.rmtree(target, ignore_errors=True)
        for path in sorted(source.rglob("*")):
            if path.is_dir() or path.suffix in (".zip", ".pkl") or "__pycache__" in path.parts:
                continue
            copy = target / path.relative_to(source)
            copy.parent.mkdir(parents=True, exist_ok=True)
            if path.suffix == ".md":
                text = path.read_text(encoding="utf-8")
                if not re.match(r"#\s", text):
                    text = f"# {path.relative_to(ROOT).as_posix()}\n\n{text}"
                copy.write_text(text, encoding="utf-8")
            else:
                shutil.copyfile(path, copy)


class CommittedLinks(SphinxPostTransform):
    """A link of a copied page (:func:`copy_committed`) to what the site has no page or download
    for, a folder (``[episodes/](episodes/)``) or a file of the repository outside the copied
    folders (``../../scripts/give_way.py``), stays as its text where the target exists in the
    repository; where it does not, MyST reports it. Runs before MyST's resolver (priority 9)."""

    default_priority = 8

    def run(self, **kwargs) -> None:
        page = Path(self.env.doc2path(self.env.docname)).resolve()
        sources = [source / page.relative_to(DOCS / name) for name, source in COMMITTED.items() if DOCS / name in page.parents]
        if not sources:
            return
        source_page = sources[0]
        for node in list(self.document.findall(addnodes.pending_xref)):
            target = node.get("reftarget", "")
            if node.get("reftype") != "myst" or "://" in target:
                continue
            in_copy = (page.parent / target).resolve()
            in_repository = (source_page.parent / target).resolve()
            if (in_copy.is_dir() or not in_copy.exists()) and in_repository.exists() and ROOT in in_repository.parents:
                node.replace_self(node[0].deepcopy())


# -- docstrings ----------------------------------------------------------------------------

_MARKDOWN_SECTION = re.compile(r"^## \S")
_ROLE = re.compile(r":(?P<role>[a-z]+(?::[a-z]+)?):`(?P<target>[^`]+)`")


def is_markdown(lines: list[str]) -> bool:
    """A docstring is Markdown when it has a Markdown section heading (``## Name``)."""
    return any(_MARKDOWN_SECTION.match(line) for line in lines)


def to_myst(lines: list[str]) -> list[str]:
    """Markdown docstring lines as MyST: each ``## Name`` heading becomes a rubric (a docstring
    cannot open sections of the page), each reStructuredText role ``:class:`x``` MyST's
    ``{class}`x```, and a table row with more cells than its header has the extra ``|`` of its
    last cell escaped (a row's text, as ``|a|^2``, reads well in ``help()`` unescaped)."""
    out = []
    columns = 0
    for i, line in enumerate(lines):
        if _MARKDOWN_SECTION.match(line):
            out += [f"```{{rubric}} {line[3:].strip()}", "```"]
            continue
        line = _ROLE.sub(lambda m: f"{{{m['role']}}}`{m['target']}`", line)
        row = line.strip()
        if not row.startswith("|"):
            columns = 0
        elif columns == 0 and i + 1 < len(lines) and re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", lines[i + 1].strip()):
            columns = len(_cells(row))  # a header: the separator row follows
        elif columns and len(cells := _cells(row)) > columns:
            cells[columns - 1 :] = [r"\|".join(cells[columns - 1 :])]
            line = line[: len(line) - len(line.lstrip())] + "|" + "|".join(cells) + "|"
        out.append(line)
    return out


def _cells(row: str) -> list[str]:
    """The cells of a pipe-table row ``| a | b |``, split at every ``|``."""
    return row.strip().removeprefix("|").removesuffix("|").split("|")


class MarkdownBlock(SphinxDirective):
    """``.. markdown::`` parses its content as MyST Markdown into nodes of the page, the way
    docutils' ``include`` does with its ``parser`` option: into a document of its own, whose
    children are returned."""

    has_content = True

    def run(self) -> list[nodes.Node]:
        from myst_parser.mdit_to_docutils.sphinx_ import SphinxRenderer
        from myst_parser.parsers.mdit import create_md_parser

        source, _ = self.get_source_info()
        document = new_document(source, self.state.document.settings)
        document.reporter = self.state.document.reporter  # its warnings are the page's
        parser = create_md_parser(self.env.myst_config, SphinxRenderer)
        parser.options["document"] = document
        parser.render("\n".join(self.content))
        return list(document.children)


def markdown_docstring(app, what, name, obj, options, lines: list[str]) -> None:
    """autodoc-process-docstring: a Markdown docstring goes to ``.. markdown::``, unchanged but for
    :func:`to_myst`."""
    if is_markdown(lines):
        lines[:] = [".. markdown::", "", *("   " + line if line.strip() else "" for line in to_myst(lines)), ""]


def no_type_docstring(app, what, name, obj, options, lines: list[str]) -> None:
    """autodoc-process-docstring: data without a docstring of its own (:func:`undocumented_data`)
    shows none, not its type's (a dict's, an ndarray's)."""
    if what == "data" and name in UNDOCUMENTED:
        lines[:] = []


def private_reference(app, env, node, contnode):
    """missing-reference: a reference to a private name (``_horner``) has no page to point to, as
    private names are not documented; it is accepted, as plain text, where the name exists in the
    code, and stays an error where it does not."""
    target = node.get("reftarget", "")
    if node.get("refdomain") != "py" or not target.rpartition(".")[2].startswith("_"):
        return None
    scopes = [node.get("py:module"), ".".join(filter(None, [node.get("py:module"), node.get("py:class")])), None]
    for scope in dict.fromkeys(scopes):
        dotted = f"{scope}.{target}" if scope else target
        if _exists(dotted):
            return contnode
    return None


def _exists(dotted: str) -> bool:
    """Whether ``package.module.Class.name`` names an object of the package."""
    if not dotted.startswith(PACKAGE + "."):
        return False
    parts = dotted.split(".")
    for split in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        for attr in parts[split:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


def foreign_function(app, what, name, obj, skip, options) -> bool | None:
    """autodoc-skip-member: a module-level function held by a class (a dataclass field's default,
    as ``TaskSpec.demand = outcomes.requirement``) is not one of the class's methods: it is
    documented where it is defined, and its docstring's references are that module's."""
    if what == "class" and inspect.isfunction(obj) and "." not in obj.__qualname__:
        return True
    return None


def google_sections(app, what, name, obj, options, lines: list[str]) -> None:
    """autodoc-process-docstring: napoleon's Google style for every reStructuredText docstring but
    those of data, attributes and properties, whose prose often starts "Name: ..." or "Name (unit):
    ...", which napoleon's inline-attribute rule would take for a type."""
    if what in ("data", "attribute", "property") or is_markdown(lines):
        return
    lines[:] = napoleon.GoogleDocstring(lines, NAPOLEON, app, what, name, obj, options).lines()


# -- the command line ------------------------------------------------------------------------


class CommandOptions(SphinxDirective):
    """``.. lipm-push-commands::``: a section per ``lipm-push`` subcommand, its one-line help and a
    table of its options, read from the parsers themselves (:mod:`lipm_push_env.cli` and each
    subcommand's ``add_arguments``), so the page cannot drift from the code."""

    def run(self) -> list[nodes.Node]:
        from lipm_push_env import cli

        sections = []
        for name in cli.SUBCOMMANDS:
            parser = _subparser(cli.build_parser(name), name)
            section = nodes.section(ids=[f"lipm-push-{name}"], names=[f"lipm-push {name}"])
            section += nodes.title("", "", nodes.literal(text=f"lipm-push {name}"))
            section += nodes.paragraph(text=parser.description or "")
            actions = [a for a in parser._actions if a.help != argparse.SUPPRESS and a.dest != "help"]
            rows = [(_invocation(a), _default(a), _help(parser, a)) for a in actions]
            section += _table(("option", "default", "meaning"), rows) if rows else nodes.paragraph(text="No options.")
            self.state.document.note_implicit_target(section)
            sections.append(section)
        return sections


def _subparser(parser: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser:
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return sub.choices[name]


def _invocation(action: argparse.Action) -> str:
    """How an option is written: its flags and, unless it is a switch, its argument."""
    if action.nargs == 0:
        return ", ".join(action.option_strings)
    meta = action.metavar or ("{" + ",".join(map(str, action.choices)) + "}" if action.choices else action.dest.upper())
    meta = " ".join(meta) if isinstance(meta, tuple) else meta
    meta = {"?": f"[{meta}]", "*": f"[{meta} ...]", "+": f"{meta} [{meta} ...]"}.get(action.nargs, meta)
    return ", ".join(action.option_strings or [action.dest]) + f" {meta}"


def _default(action: argparse.Action) -> str:
    """The option's default, blank for a switch's False and an unset None."""
    if action.default in (None, False, argparse.SUPPRESS) or action.nargs == 0:
        return ""
    return " ".join(map(str, action.default)) if isinstance(action.default, (list, tuple)) else str(action.default)


def _help(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    """The option's help as ``--help`` prints it (``%(default)s`` and the like filled in)."""
    text = action.help or ""
    values = {**vars(action), "prog": parser.prog}
    values = {k: (v.__name__ if hasattr(v, "__name__") else v) for k, v in values.items()}
    return text % values if "%" in text else text


def _table(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> nodes.table:
    """A table node: the header, then the rows, their first two cells (option, default) as code."""
    table = nodes.table(classes=["lipm-push-options"])
    group = nodes.tgroup(cols=len(header))
    table += group
    group += [nodes.colspec(colwidth=width) for width in (3, 1, 6)[: len(header)]]

    def row(cells, literal: bool) -> nodes.row:
        r = nodes.row()
        for i, text in enumerate(cells):
            inline = nodes.literal(text=text) if literal and i < 2 and text else nodes.Text(text)
            r += nodes.entry("", nodes.paragraph("", "", inline))
        return r

    group += nodes.thead("", row(header, False))
    group += nodes.tbody("", *(row(cells, True) for cells in rows))
    return table


def setup(app):
    app.connect("builder-inited", write_api_pages)
    app.connect("builder-inited", copy_committed)
    app.connect("autodoc-skip-member", foreign_function)
    app.connect("autodoc-process-docstring", no_type_docstring)
    app.connect("autodoc-process-docstring", google_sections)
    app.connect("autodoc-process-docstring", markdown_docstring)
    app.add_directive("markdown", MarkdownBlock)
    app.add_directive("lipm-push-commands", CommandOptions)
    app.connect("missing-reference", private_reference)
    app.add_post_transform(CommittedLinks)
    return {"parallel_read_safe": True}
