"""MkDocs hook: fills the generated parts of the mpsframe documentation.

A page asks for generated content with an HTML comment on a line of its own;
the hook replaces the comment when MkDocs reads the page, so the reference can
never drift from the code:

``<!-- mpsframe:config -->``
    the config reference, from the pydantic model of the registered components
    (:func:`mpsframe.config.build_model`): every key, type, default, unit, description;
``<!-- mpsframe:components KIND -->``
    the registered components of one kind (:func:`mpsframe.plugins.get_registry`)
    with their docstrings (equations, references) and parameters;
``<!-- mpsframe:docstring DOTTED.NAME -->``
    the numpydoc docstring of a class, function or module, as Markdown;
``<!-- mpsframe:hooks -->``
    the plugin hooks of :mod:`mpsframe.hookspecs`;
``<!-- mpsframe:include PATH [LANG] -->``
    a file of the repository as a code block;
``<!-- mpsframe:cli COMMAND -->``
    the ``--help`` text of an ``mpsframe`` subcommand.

Generation problems are raised as errors, so ``mkdocs build --strict`` fails on them.
"""

from __future__ import annotations

import importlib
import inspect
import json
import re
import types
import typing
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MARKER = re.compile(r"^<!--\s*mpsframe:(\w+)\s*(.*?)\s*-->\s*$", re.M)
SECTION_HEADERS = {"Parameters", "Attributes", "Returns", "Raises", "Yields", "Other Parameters", "Notes",
                   "References", "Examples", "See Also", "Warnings"}
LIST_SECTIONS = {"Parameters", "Attributes", "Returns", "Raises", "Yields", "Other Parameters"}
KIND_CONFIG = {
    "kernel": ("kernel", "name"), "pressure": ("pressure", "solver"), "viscosity": ("viscosity", "model"),
    "turbulence": ("turbulence", "model"),
    "scene": ("scene", "name"), "boundary": ("boundaries", None), "probe": ("probes", "name"), "metric": (None, None),
}


# ---------------------------------------------------------------------------
# Markdown helpers
# ---------------------------------------------------------------------------
_CODE = re.compile(r"(``.+?``|`[^`]+`)")


def escape(text: str) -> str:
    """Escape Markdown/HTML specials in prose, leaving code spans alone."""
    parts = _CODE.split(text)
    for i in range(0, len(parts), 2):
        p = parts[i].replace("\\", "\\\\").replace("*", "\\*").replace("[", "\\[").replace("]", "\\]")
        parts[i] = p.replace("<", "&lt;").replace(">", "&gt;")
    for i in range(1, len(parts), 2):
        if parts[i].startswith("``"):  # rst literal -> Markdown code span
            parts[i] = "`" + parts[i][2:-2] + "`"
    out = "".join(parts)
    # rst roles (:class:`~x.Y`, :func:`x`) keep only the code
    return re.sub(r":(?:class|func|meth|mod|data|attr):(`[^`]+`)", lambda m: m.group(1).replace("~", ""), out)


def cell(text) -> str:
    return escape(str(text)).replace("|", "\\|").replace("\n", " ")


def docstring_md(doc: str | None, heading_level: int = 4) -> str:
    """numpydoc docstring -> Markdown (sections in bold, parameter lists as lists,
    ``::`` blocks and indented blocks as code)."""
    if not doc:
        return ""
    lines = inspect.cleandoc(doc).splitlines()
    out: list[str] = []
    section = None
    i = 0
    while i < len(lines):
        line = lines[i]
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        stripped = line.strip()
        if stripped and nxt.strip() and set(nxt.strip()) <= {"-", "="} and len(nxt.strip()) >= len(stripped) >= 3:
            section = stripped
            out += ["", f"**{escape(stripped)}**", ""]
            i += 2
            continue
        if section in LIST_SECTIONS and stripped and not line.startswith(" ") and (
                stripped.endswith("::") or (" : " not in stripped and not nxt.startswith(" "))):
            section = None  # prose or a literal block after the list: the list has ended
        if section in LIST_SECTIONS and stripped and not line.startswith(" "):
            name, _, typ = stripped.partition(" : ")
            desc = []
            i += 1
            while i < len(lines) and (lines[i].startswith(" ") or not lines[i].strip()):
                if lines[i].strip():
                    desc.append(lines[i].strip())
                elif i + 1 < len(lines) and not lines[i + 1].startswith(" "):
                    break
                i += 1
            head = f"- `{name.strip()}`" + (f" ({escape(typ.strip())})" if typ else "")
            out.append(head + (": " + escape(" ".join(desc)) if desc else ""))
            continue
        if stripped.endswith("::") or (line.startswith("    ") and (not out or not out[-1].strip())
                                        and section not in LIST_SECTIONS):
            # a literal block: the indented lines that follow (or this one)
            if stripped.endswith("::"):
                text = stripped[:-1] if not stripped.endswith(" ::") else stripped[:-3]
                if text:
                    out.append(escape(text))
                i += 1
            block = []
            while i < len(lines) and (lines[i].startswith(" ") or not lines[i].strip()):
                block.append(lines[i])
                i += 1
            while block and not block[-1].strip():
                block.pop()
            while block and not block[0].strip():
                block.pop(0)
            if block:
                indent = min(len(b) - len(b.lstrip()) for b in block if b.strip())
                out += ["", "```text", *[b[indent:] for b in block], "```", ""]
            continue
        out.append(escape(stripped) if stripped else "")
        i += 1
    return "\n".join(out).strip() + "\n"


def table(header, rows) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------
# Config reference
# ---------------------------------------------------------------------------
def _is_model(tp) -> bool:
    from pydantic import BaseModel

    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _strip_annotated(tp):
    while typing.get_origin(tp) is typing.Annotated:
        tp = typing.get_args(tp)[0]
    return tp


def _union_members(tp):
    tp = _strip_annotated(tp)
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return [a for a in typing.get_args(tp) if a is not type(None)]
    return [tp]


def type_name(tp) -> str:
    tp = _strip_annotated(tp)
    origin = typing.get_origin(tp)
    if origin is typing.Literal:
        return "one of " + ", ".join(f"`{a}`" for a in typing.get_args(tp))
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        names = [type_name(a) for a in args if a is not type(None)]
        return " or ".join(names) + (" or null" if type(None) in args else "")
    if origin in (list, tuple):
        args = typing.get_args(tp)
        return f"list of {type_name(args[0])}" if args else "list"
    if origin is dict:
        return "mapping"
    if _is_model(tp):
        return "section"
    return getattr(tp, "__name__", str(tp))


def _constraints(field) -> str:
    ops = {"gt": ">", "ge": "≥", "lt": "<", "le": "≤"}
    out = []
    for m in field.metadata:
        for attr, op in ops.items():
            v = getattr(m, attr, None)
            if v is not None:
                out.append(f"{op} {v}")
    return ", ".join(out)


def _default(field) -> str:
    from pydantic_core import PydanticUndefined

    if field.default is not PydanticUndefined:
        value = field.default
    elif field.default_factory is not None:
        try:
            value = field.default_factory()
        except TypeError:
            return "(computed)"
    else:
        return "**required**"
    if _is_model(type(value)):
        return "(section)"
    if value is None:
        return "null (derived)"
    return f"`{json.dumps(value, default=str)}`"


_UNIT = re.compile(r"\[([^\[\]]+)\]")


def _unit(desc: str) -> str:
    units = [u for u in _UNIT.findall(desc or "") if not u.startswith("(")]
    return units[0] if units else "–"


def model_rows(model, prefix: str, skip=()) -> list[list[str]]:
    """Rows (key, type, default, unit, description) of a pydantic model, nested sections flattened."""
    rows = []
    for name, field in model.model_fields.items():
        if name in skip:
            continue
        key = f"{prefix}{name}"
        members = _union_members(field.annotation)
        if len(members) == 1 and _is_model(members[0]):
            rows += model_rows(members[0], key + ".")
            continue
        typ = type_name(field.annotation)
        cons = _constraints(field)
        desc = field.description or ""
        rows.append([f"`{key}`", cell(typ + (f" ({cons})" if cons else "")).replace("\\|", "|"),
                     _default(field), cell(_unit(desc)), cell(desc)])
    return rows


HEADER = ["key", "type", "default", "unit", "description"]


def config_reference() -> str:
    from mpsframe.config import SELECTORS, build_model

    model = build_model()
    out = []
    fields = model.model_fields
    component_sections = [k for k in SELECTORS]
    for key, field in fields.items():
        if key in component_sections:
            kind, selector, default = SELECTORS[key]
            out.append(f"## `{key}`\n")
            out.append(f"Chosen by `{key}.{selector}` (default `{default}`); the keys depend on the choice "
                       f"(a key the chosen {kind} does not take is an error).\n")
            for member in _union_members(field.annotation):
                name = member.model_fields[selector].default
                out.append(f"### `{key}.{selector}: {name}`\n")
                first = (inspect.cleandoc(member.__doc__ or "").split("\n\n")[0]).replace("\n", " ")
                if first:
                    out.append(escape(first) + f" ([{kind} `{name}`](components/{kind}.md#{_anchor(name)}))\n")
                rows = model_rows(member, f"{key}.", skip=(selector,))
                out.append(table(HEADER, rows) if rows else "No further keys.\n")
        elif key == "boundaries":
            out.append("## `boundaries`\n")
            out.append("One optional section per registered boundary handler; a scene adds the handlers it needs "
                       "(e.g. `wall`) with their defaults, and a section given here configures or adds one.\n")
            bmodel = _union_members(field.annotation)[0]
            for bname, bfield in bmodel.model_fields.items():
                params = _union_members(bfield.annotation)[0]
                out.append(f"### `boundaries.{bname}`\n")
                rows = model_rows(params, f"boundaries.{bname}.")
                out.append(table(HEADER, rows) if rows else "No keys.\n")
        elif key == "probes":
            out.append("## `probes`\n")
            out.append("A list of probes, each `{name: ..., <keys>}`; default: the probes the scene names. "
                       "Each probe writes its variables at every output frame; a sensor (`pressure_sensor`, `wave_gauge`, "
                       "`force`) writes a time series on its own interval instead ([Sensors](sensors.md)).\n")
            inner = _union_members(field.annotation)[0]  # list[...]
            probe_types = _union_members(typing.get_args(_strip_annotated(inner))[0])
            for pm in probe_types:
                pname = pm.model_fields["name"].default
                out.append(f"### `probes: - name: {pname}`\n")
                rows = model_rows(pm, "probes[].", skip=("name",))
                out.append(table(HEADER, rows) if rows else "No further keys.\n")
        else:
            members = _union_members(field.annotation)
            if _is_model(members[0]):
                out.append(f"## `{key}`\n")
                doc = inspect.cleandoc(members[0].__doc__ or "")
                if doc and not doc.startswith("!!! abstract") and "Usage docs" not in doc:
                    out.append(escape(doc.split("\n\n")[0]) + "\n")
                out.append(table(HEADER, model_rows(members[0], f"{key}.")))
            else:
                out.append(f"## `{key}`\n")
                out.append(table(HEADER, model_rows(model, "", skip=[k for k in fields if k != key])))
    return "\n".join(out)


def _anchor(name: str) -> str:
    return re.sub(r"[^a-z0-9_-]", "", name.lower().replace(" ", "-"))


# ---------------------------------------------------------------------------
# Components
# ---------------------------------------------------------------------------
def components(kind: str) -> str:
    from mpsframe.plugins import KINDS, get_registry

    if kind not in KINDS:
        raise ValueError(f"mpsframe:components {kind!r}: kinds are {', '.join(KINDS)}")
    reg = get_registry()
    entries = reg.entries(kind)
    if not entries:
        return "*No component of this kind is registered.*\n"
    section, selector = KIND_CONFIG.get(kind, (None, None))
    out = [table(["name", "origin", "summary"],
                 [[f"[`{e.name}`](#{_anchor(e.name)})", cell(e.origin), cell(_summary(e))] for e in entries])]
    for e in entries:
        comp = e.component
        out.append(f"## {e.name}\n")
        lines = [f"*origin*: {escape(e.origin)}"]
        if kind == "kernel":
            mod, func = comp.import_path
            lines.append(f"*weight function*: `{mod}.{func}`")
        else:
            lines.append(f"*class*: `{comp.__module__}.{comp.__qualname__}`")
        if section and selector and section != "probes":
            lines.append(f"*select*: `{section}.{selector}: {e.name}`")
        elif section == "boundaries":
            lines.append(f"*configure*: `boundaries.{e.name}: {{...}}`")
        elif section == "probes":
            lines.append(f"*select*: `probes: [{{name: {e.name}}}]`")
        out.append("  \n".join(lines) + "\n")
        if kind == "kernel":
            out.append(docstring_md(comp.doc))
            if comp.reference:
                out.append(f"**Reference**: {escape(comp.reference)}\n")
            if comp.lambda_analytic:
                lam = ", ".join(f"{d}D: {c:.6g} re²" for d, c in sorted(comp.lambda_analytic.items()))
                out.append(f"**Continuous λ**: {lam}\n")
        else:
            out.append(docstring_md(comp.__doc__))
        params = getattr(comp, "Params", None)
        if params is not None:
            prefix = {"boundaries": f"boundaries.{e.name}.", "probes": "probes[].", None: ""}.get(section, f"{section}.")
            skip = (selector,) if selector else ()
            rows = model_rows(params, prefix, skip=skip)
            if rows:
                out.append("**Parameters**\n")
                out.append(table(HEADER, rows))
    return "\n".join(out)


def _summary(entry) -> str:
    comp = entry.component
    doc = comp.doc if entry.kind == "kernel" else (comp.__doc__ or "")
    first = inspect.cleandoc(doc).split("\n\n")[0].replace("\n", " ") if doc else ""
    return first[:160] + ("…" if len(first) > 160 else "")


# ---------------------------------------------------------------------------
# Docstrings, hooks, files, CLI
# ---------------------------------------------------------------------------
def _resolve(dotted: str):
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(f"mpsframe:docstring: cannot import {dotted!r}")


def docstring(dotted: str) -> str:
    obj = _resolve(dotted)
    doc = inspect.getdoc(obj)
    if not doc:
        raise ValueError(f"mpsframe:docstring: {dotted} has no docstring")
    return docstring_md(doc)


def hooks() -> str:
    from mpsframe import hookspecs

    out = []
    for name, fn in inspect.getmembers(hookspecs, inspect.isfunction):
        if not name.startswith("mpsframe_"):
            continue
        sig = str(inspect.signature(fn))
        out.append(f"### `{name}{sig}`\n")
        out.append(docstring_md(fn.__doc__))
    return "\n".join(out)


def include(args: str) -> str:
    parts = args.split()
    path = ROOT / parts[0]
    lang = parts[1] if len(parts) > 1 else {".py": "python", ".toml": "toml", ".yaml": "yaml"}.get(path.suffix, "text")
    text = path.read_text().rstrip("\n")
    return f"```{lang}\n{text}\n```\n"


def cli_help(args: str) -> str:
    from mpsframe.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    words = args.split()
    p = sub.choices[words[0]] if words else parser
    text = p.format_help().replace("usage: ", "usage: ", 1)
    return f"```text\n{text.rstrip()}\n```\n"


GENERATORS = {
    "config": lambda a: config_reference(),
    "components": components,
    "docstring": docstring,
    "hooks": lambda a: hooks(),
    "include": include,
    "cli": cli_help,
}


def expand(markdown: str) -> str:
    """Replace every ``<!-- mpsframe:... -->`` marker in ``markdown``."""

    def repl(m):
        what, args = m.group(1), m.group(2)
        if what not in GENERATORS:
            raise ValueError(f"unknown generated-docs marker mpsframe:{what} (known: {', '.join(GENERATORS)})")
        return GENERATORS[what](args)

    return MARKER.sub(repl, markdown)


def on_page_markdown(markdown, page, config, files, **kwargs):  # MkDocs event
    return expand(markdown)


#: method pages other engineers write; listed under "Methods" when they exist
METHOD_PAGES = (("Projection MPS (PPE)", "ppe.md"), ("Rheology", "rheology.md"),
                ("Open boundaries", "open_boundaries.md"))


def _nav_files(nav) -> set:
    out = set()
    for item in nav or []:
        value = list(item.values())[0] if isinstance(item, dict) else item
        if isinstance(value, list):
            out |= _nav_files(value)
        elif isinstance(value, str):
            out.add(value)
    return out


def on_config(config, **kwargs):  # MkDocs event
    """Add the method pages (and any other page not in the nav) under "Methods",
    so that a page written after mkdocs.yml still appears."""
    import os

    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    docs = Path(config["docs_dir"])
    listed = _nav_files(config["nav"])
    extra = [{title: f} for title, f in METHOD_PAGES if (docs / f).exists() and f not in listed]
    known = {f for _, f in METHOD_PAGES}
    for p in sorted(docs.rglob("*.md")):
        rel = p.relative_to(docs).as_posix()
        if rel not in listed and rel not in known and not rel.startswith("hooks/"):
            title = p.stem.replace("_", " ").replace("-", " ").capitalize()
            extra.append({title: rel})
    if extra and config["nav"] is not None:
        for item in config["nav"]:
            if isinstance(item, dict) and "Methods" in item:
                item["Methods"] += extra
                break
        else:
            config["nav"].insert(-1, {"Methods": extra})
    return config
