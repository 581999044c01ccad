"""mkdocs hook: pages whose content is generated from the source at build time, so it cannot go stale.

A page marks a generated block with ``<!-- generated: NAME -->``; :data:`GENERATORS` maps each NAME to
the function that writes its markdown:

* ``config``: every field of :class:`episodic_air.config.AIRConfig`, section by section, with its
  type, its value in each preset and its docstring (read from ``src/episodic_air/config.py``);
* ``equations``: each equation of the paper and the code whose docstrings name it ("Eq N", "Eq N-M");
* ``buildings-link``: a link to the buildings page where ``docs/buildings.md`` exists, plain words elsewhere.

An unknown NAME fails the build. Pages that may not exist yet (:data:`OPTIONAL_PAGES`) join the nav
when their file is there (``on_config``).
"""

from __future__ import annotations

import ast
import re
from collections.abc import Callable
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src" / "episodic_air"
_MARK = re.compile(r"<!-- generated: ([\w-]+) -->")
_DOCS = {"dir": ROOT / "docs"}  # the site's docs_dir, as on_config found it


def _attribute_docs(path: Path) -> dict[str, dict[str, str]]:
    """class name -> field name -> the string literal that follows the field's annotated assignment."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: dict[str, dict[str, str]] = {}
    for node in tree.body:
        if not isinstance(node, ast.ClassDef):
            continue
        docs: dict[str, str] = {}
        body = node.body
        for a, b in zip(body, body[1:], strict=False):
            if (isinstance(a, ast.AnnAssign) and isinstance(a.target, ast.Name) and isinstance(b, ast.Expr)
                    and isinstance(b.value, ast.Constant) and isinstance(b.value.value, str)):
                docs[a.target.id] = b.value.value
        out[node.name] = docs
    return out


def _one_line(text: str) -> str:
    """A docstring as one table cell: whitespace joined, reST roles and literals as markdown code."""
    text = " ".join(text.split())
    text = re.sub(r":(?:func|class|data|attr|mod|meth):`~?([^`]+)`", r"`\1`", text)
    return text.replace("``", "`").replace("|", "\\|")


def _value(v: Any) -> str:
    if isinstance(v, tuple):
        v = list(v)
    if v == []:
        return "unset"
    return f"`{v!r}`".replace("|", "\\|")


def config_fields() -> str:
    """Every configuration field: key, type, the three presets' values, what it does."""
    from episodic_air.config import PRESETS, AIRConfig

    docs = _attribute_docs(SRC / "config.py")
    presets = {name: make() for name, make in PRESETS.items()}
    lines: list[str] = []
    for section in fields(AIRConfig):
        cls = type(getattr(presets["paper"], section.name))
        if not is_dataclass(cls):
            continue
        head = _one_line(cls.__doc__ or "").split(". ")[0].rstrip(".")
        lines += [f"### `[{section.name}]`", "", f"{head}.", "",
                  "| key | type | " + " | ".join(f"`{p}`" for p in presets) + " | what it does |",
                  "|---|---|" + "---|" * len(presets) + "---|"]
        for f in fields(cls):
            values = [getattr(getattr(cfg, section.name), f.name) for cfg in presets.values()]
            cells = [f"**{_value(v)}**" if v != values[0] else _value(v) for v in values]
            tp = str(f.type).replace("|", "\\|")
            doc = _one_line(docs.get(cls.__name__, {}).get(f.name, ""))
            lines.append(f"| `{f.name}` | `{tp}` | " + " | ".join(cells) + f" | {doc} |")
        lines.append("")
    return "\n".join(lines)


EQUATIONS: dict[int, str] = {
    1: "an episode: a sequence of events and its goal", 2: "an event e = {o, b, r}", 3: "the observation o",
    4: "the behavior b, a set of motor schemata", 5: "the goal g, a perceptual state",
    6: "TD(lambda) prediction of each reading", 7: "the TD(lambda) update and its trace",
    8: "an event where the prediction's RMS error peaks", 9: "the similarity f_L of two readings",
    10: "the relevant episodes: the K latest whose goal matches", 11: "the belief over an episode's events",
    12: "the sensor model", 13: "the motion model", 14: "the Poisson pmf of the forward distance",
    15: "the belief's entropy", 16: "novelty: the entropy test", 17: "the matched event",
    18: "an event's utility", 19: "Gamma+(b): the events after the matched one, by behavior",
    20: "the behavior selected", 21: "the goal chosen by motivation (one drive per goal)",
    22: "the reward from reaching the goal", 23: "the reward's terms weighted",
}
_EQ = re.compile(r"\bEqs?\.? ?(\d+)(?: ?- ?(\d+))?")
_CORE = ("episodic", "memory", "behavior")


def _named_equations(doc: str) -> set[int]:
    found: set[int] = set()
    for a, b in _EQ.findall(doc):
        lo, hi = int(a), int(b or a)
        # A wide range ("Eq 6-23") names a whole cycle, not each equation's code.
        if 1 <= lo <= hi <= len(EQUATIONS) and hi - lo <= 3:
            found.update(range(lo, hi + 1))
    return found


def equation_map() -> str:
    """Each equation of the paper, and the modules and objects of the core whose docstrings name it."""
    where: dict[int, dict[str, list[str]]] = {n: {} for n in EQUATIONS}
    paths = sorted(p for d in _CORE for p in (SRC / d).glob("*.py") if not p.name.startswith("_"))
    paths.append(SRC / "agent.py")
    for path in paths:
        module = "episodic_air." + ".".join(path.relative_to(SRC).with_suffix("").parts)
        tree = ast.parse(path.read_text(encoding="utf-8"))
        nodes: list[tuple[str, ast.AST]] = [("", tree)]
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
                nodes.append((node.name, node))
        for name, node in nodes:
            doc = ast.get_docstring(node) or ""  # type: ignore[arg-type]
            for n in _named_equations(doc):
                objs = where[n].setdefault(module, [])
                if name and not name.startswith("_") and name not in objs:
                    objs.append(name)
    lines = ["| Eq | what | where (module: the public objects whose docstring names it) |", "|---|---|---|"]
    for n, what in EQUATIONS.items():
        cells = [f"`{m}`" + (": " + ", ".join(f"`{o}`" for o in objs[:6]) + (", ..." if len(objs) > 6 else "")
                             if objs else "") for m, objs in sorted(where[n].items())]
        lines.append(f"| {n} | {what} | " + ("<br>".join(cells) or "-") + " |")
    return "\n".join(lines)


def buildings_link() -> str:
    """The buildings page as a link from ``guides/``, or its name where the page is not written yet."""
    return "[the buildings page](../buildings.md)" if (_DOCS["dir"] / "buildings.md").exists() else "the buildings page"


GENERATORS: dict[str, Callable[[], str]] = {"config": config_fields, "equations": equation_map,
                                            "buildings-link": buildings_link}

OPTIONAL_PAGES: dict[str, tuple[str, str]] = {"buildings.md": ("Guides", "Generated buildings")}
"""A page that another change adds: its file -> (the nav section it joins, its title)."""


def on_config(config: Any) -> Any:
    """Add each optional page whose file exists to the end of its nav section."""
    docs = _DOCS["dir"] = Path(config["docs_dir"])
    for src, (section, title) in OPTIONAL_PAGES.items():
        if not (docs / src).exists():
            continue
        for entry in config["nav"] or []:
            if isinstance(entry, dict) and section in entry and isinstance(entry[section], list):
                if not any(src in item.values() for item in entry[section] if isinstance(item, dict)):
                    entry[section].append({title: src})
    return config


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """Replace each ``<!-- generated: NAME -->`` mark with its generator's markdown."""
    def sub(m: re.Match[str]) -> str:
        name = m.group(1)
        if name not in GENERATORS:
            raise KeyError(f"{page.file.src_path}: unknown generated block '{name}' (known: {', '.join(GENERATORS)})")
        return GENERATORS[name]()

    return _MARK.sub(sub, markdown)
