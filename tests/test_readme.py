"""The README and the site's pages: examples that run as printed, tables that agree with their JSONs, an
artifact index that lists every file under docs/, and a README a user reads in five minutes."""

import contextlib
import fnmatch
import io
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
_TABLE = re.compile(r"<!-- table: ([\w-]+) -->")
_BLOCK = re.compile(r"<!-- table: [\w-]+ -->\n.*?<!-- /table -->", re.S)

# Each example is printed twice, in the README and on its guide page: both copies run.
LIBRARY_EXAMPLES = [README, DOCS / "guides" / "library.md"]
WORLD_EXAMPLES = [README, DOCS / "guides" / "gymnasium.md"]


def pages() -> list[Path]:
    """Every markdown page of the site (docs/, the mkdocs docs_dir)."""
    return sorted(p for p in DOCS.rglob("*.md") if "hooks" not in p.parts)


def example(path: Path, name: str) -> str:
    text = path.read_text(encoding="utf-8")
    found = re.search(rf"<!-- example: {name} -->\n```python\n(.*?)```", text, re.S)
    assert found, f"{path.name}: no python block after <!-- example: {name} -->"
    return found.group(1)


@pytest.mark.parametrize("path", LIBRARY_EXAMPLES, ids=lambda p: p.name)
def test_library_example_runs_and_turns_after_the_third_door(path: Path) -> None:
    code = example(path, "library")
    namespace: dict[str, object] = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, f"{path.name}:library", "exec"), namespace)  # noqa: S102 - our own page
    chosen = namespace["chosen"]
    assert isinstance(chosen, dict) and chosen
    printed = out.getvalue().strip()
    assert printed in code  # the output shown on the page is the output it gives
    assert all(b == 0 for x, b in chosen.items() if x < 10.0)  # forward along the first two doors
    assert all(b == 1 for x, b in chosen.items() if x >= 11.0)  # turning after the third


@pytest.mark.parametrize("path", WORLD_EXAMPLES, ids=lambda p: p.name)
def test_world_example_runs(path: Path) -> None:
    namespace: dict[str, object] = {}
    exec(compile(example(path, "world"), f"{path.name}:world", "exec"), namespace)  # noqa: S102 - our own page
    obs, info = namespace["obs"], namespace["info"]
    assert getattr(obs, "shape", None) == (32,) and isinstance(info, dict)


def test_behavior_actions_example_leaves_the_room() -> None:
    code = example(DOCS / "guides" / "gymnasium.md", "behavior-actions")
    namespace: dict[str, object] = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "gymnasium.md:behavior-actions", "exec"), namespace)  # noqa: S102 - our own page
    printed = out.getvalue().strip()
    assert printed == "exit_room done" and f"# {printed}" in code
    assert 0 < int(namespace["tick"]) < 399  # the manoeuvre ended on its own trigger, before the loop ran out


def _tabled() -> list[Path]:
    return [p for p in [README, *pages()] if _TABLE.search(p.read_text(encoding="utf-8"))]


def test_the_pages_with_tables_are_the_expected_ones() -> None:
    """The check below runs over every page that carries a rendered table (none is skipped by a typo)."""
    names = {p.relative_to(ROOT).as_posix() for p in _tabled()}
    assert {"README.md", "docs/results.md", "docs/results-replay.md", "docs/experimental.md",
            "docs/concepts/manoeuvres.md", "docs/guides/errands.md", "docs/research-log/2026-12-24.md"} <= names


@pytest.mark.parametrize("path", _tabled(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_table_agrees_with_its_json(path: Path) -> None:
    """Each marked table is what its committed JSON under docs/ renders to."""
    from episodic_air.readme_tables import TABLES, render

    text = path.read_text(encoding="utf-8")
    names = _TABLE.findall(text)
    assert names and set(names) <= set(TABLES), set(names) - set(TABLES)
    rendered = render(text)
    assert rendered == text, f"{path.name}: tables are stale: run python -m episodic_air.readme_tables --readme {path}"
    # Rendering leaves everything outside the blocks as it is: the prose around them is the author's.
    assert _BLOCK.sub("", rendered) == _BLOCK.sub("", text)
    # No block is empty: every marked table shows rows from its JSON.
    assert all(block.count("\n") >= 3 for block in _BLOCK.findall(text))


def test_a_changed_number_is_caught(tmp_path: Path) -> None:
    from episodic_air.readme_tables import rewrite

    text = README.read_text(encoding="utf-8")
    block = re.search(r"(<!-- table: headline -->\n)(.*?)(<!-- /table -->)", text, re.S)
    assert block is not None
    body = block.group(2)
    tampered = tmp_path / "README.md"
    tampered.write_text(text.replace(body, body.replace("100%", "99%", 1), 1), encoding="utf-8")
    assert not rewrite(tampered, check=True)
    assert rewrite(README, check=True)


def test_the_readme_is_read_in_five_minutes() -> None:
    text = README.read_text(encoding="utf-8")
    lines = text.splitlines()
    assert len(lines) <= 300
    assert max(len(line) for line in lines) <= 300
    assert lines[2:6] == ["```",
                          "make demo   # set-up + the main job: 5 demonstrations Room 8 -> Room 2, then AIR drives it "
                          "alone (runs/demo/)",
                          "make test   # set-up + ruff + mypy + pytest",
                          "```"]
    # No lab notebook: no commit hashes, no re-run history, no tuning seeds, no file a clone does not have.
    prose = _BLOCK.sub("", text)
    hashes = [w for w in re.findall(r"\b[0-9a-f]{7,40}\b", prose) if re.search(r"[a-f]", w) and re.search(r"\d", w)]
    assert hashes == []
    for phrase in ("re-run at", "tuning seed", "DESIGN.md", "traced"):
        assert phrase not in prose.lower(), phrase
    # Every relative link of the README points at a file of the repository.
    for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", prose):
        assert (ROOT / target).exists(), target


def _expand(pattern: str) -> list[str]:
    """``a/{b,c}.json`` -> ``a/b.json``, ``a/c.json`` (one brace group at a time, nested left to right)."""
    m = re.search(r"\{([^{}]*)\}", pattern)
    if not m:
        return [pattern]
    return [x for alt in m.group(1).split(",") for x in _expand(pattern[:m.start()] + alt + pattern[m.end():])]


def _artifacts() -> list[str]:
    """Every committed file under docs/ that is not a page of the site (its JSON and PNG artifacts)."""
    skip = ("hooks/", "stylesheets/", "errands/bags/")
    return sorted(p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*")
                  if p.is_file() and p.suffix != ".md" and not p.relative_to(DOCS).as_posix().startswith(skip)
                  and "__pycache__" not in p.parts)


def test_the_index_lists_every_artifact_with_its_command() -> None:
    index = (DOCS / "index.md").read_text(encoding="utf-8")
    rows = [line for line in index.splitlines() if line.startswith("| `")]
    listed: list[tuple[str, str]] = []
    for row in rows:
        first, command = row.split(" | ", 1)
        assert "`" in command, f"docs/index.md: no command for {first}"
        listed += [(pat, command) for tok in re.findall(r"`([^`]+)`", first) for pat in _expand(tok)]
    patterns = [pat for pat, _ in listed]
    missing = [a for a in _artifacts() if not any(fnmatch.fnmatchcase(a, pat) for pat in patterns)]
    assert missing == [], f"docs/index.md does not list: {missing}"
    # Each entry names a file that exists (no stale row after a rename).
    assert all(any(fnmatch.fnmatchcase(a, pat) for a in _artifacts() + ["results/REPORT.md"]) for pat in patterns)


def test_every_picture_is_shown_on_a_page() -> None:
    shown = set()
    for page in [README, *pages()]:
        base = page.parent
        for target in re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", page.read_text(encoding="utf-8")):
            shown.add((base / target).resolve())
    pictures = {p.resolve() for p in DOCS.rglob("*.png") if "bags" not in p.parts}
    assert sorted(str(p.relative_to(DOCS)) for p in pictures - shown) == []
