"""No document in the repository cites a file that is not in it.

Every Markdown file of the repository (README.md, docs/, the folders' READMEs, examples/) is read;
each relative link ``[text](path)`` and each file reference in backticks (```docs/MODELS.md```,
```params/*.yaml```, ```sil/runner.py```) must name a file or folder of the repository (globs:
at least one match). Paths under folders that runs and builds create (``out/``, ``build/``,
``.venv/``, ``firmware/gen/``, ``sim/plants/``) and paths with placeholders (``<scenario>``,
``NAME``) are outputs, not citations, and are skipped. The check itself is tested on a
throw-away tree."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SKIP_DIRS = {".venv", "build", "out", ".git", ".pytest_cache", "node_modules", "site"}
GENERATED = ("out/", "build/", ".venv/", "firmware/gen/", "sim/plants/", "/tmp/", "~", "$")
EXTS = (
    ".md",
    ".py",
    ".yaml",
    ".yml",
    ".c",
    ".h",
    ".cpp",
    ".hpp",
    ".txt",
    ".json",
    ".toml",
    ".sh",
    ".lcm",
    ".dbc",
    ".ipynb",
    ".png",
    ".csv",
    ".cmake",
    ".ld",
    ".java",
)
LINK = re.compile(r"(?<!\!)\[[^\]]*\]\(([^)\s]+)\)|!\[[^\]]*\]\(([^)\s]+)\)")
CODE = re.compile(r"`([^`\s]+)`")


def markdown_files(root: Path) -> list[Path]:
    out = []
    for p in root.rglob("*.md"):
        rel = p.relative_to(root).parts
        if not any(part in SKIP_DIRS for part in rel[:-1]):
            out.append(p)
    return sorted(out)


def _is_placeholder(s: str) -> bool:
    """``<scenario>``, ``{a,b}``, ``designs/NAME.yaml``, a user's ``my_car``: not a citation."""
    return any(c in s for c in "<>{}|") or "my_" in s or bool(re.search(r"(^|/)[A-Z][A-Z_]+(\.(?!md\b)[a-z]+|/|$)", s))


def _exists(root: Path, base: Path, ref: str) -> bool:
    ref = ref.split("#")[0].split(":")[0]
    if not ref:
        return True
    if "/" not in ref.rstrip("/") and ref.endswith("/"):
        # a folder named in a table row of its parent (`target/` beside `firmware/`): any such folder
        return any(p.is_dir() for p in root.rglob(ref.rstrip("/")) if ".venv" not in p.parts)
    for start in (base, root, root / "host" / "damperctl"):
        cand = (start / ref) if not ref.startswith("/") else root / ref.lstrip("/")
        if any(c in ref for c in "*?["):
            try:
                if any(start.glob(ref)):
                    return True
            except (ValueError, NotImplementedError):
                return True
        elif cand.exists():
            return True
    return False


def problems(root: Path) -> list[str]:
    bad = []
    for md in markdown_files(root):
        text = md.read_text(errors="replace")
        # fenced code blocks are commands and output, not citations
        prose = re.sub(r"```.*?```", "", text, flags=re.S)
        rel = md.relative_to(root)
        for m in LINK.finditer(prose):
            ref = m.group(1) or m.group(2)
            if re.match(r"^[a-z]+:", ref) or ref.startswith("#"):
                continue
            if not _exists(root, md.parent, ref):
                bad.append(f"{rel}: link to '{ref}', which is not in the repository")
        for m in CODE.finditer(prose):
            ref = m.group(1).rstrip(".,;:)")
            if "/" not in ref and not ref.endswith(".md"):
                continue  # a command, an option, a name
            if not ref.endswith(EXTS) and not ref.endswith("/"):
                continue
            if ref.startswith(GENERATED) or _is_placeholder(ref) or re.match(r"^[a-z]+://", ref):
                continue
            if not _exists(root, md.parent, ref):
                bad.append(f"{rel}: cites `{ref}`, which is not in the repository")
    return bad


def test_documents_cite_only_files_in_the_repository():
    bad = problems(ROOT)
    assert not bad, "\n".join(bad)


def test_the_check_finds_a_missing_file(tmp_path):
    # the fixture's file names are put together here, so this test file itself cites no document
    # (the repository-wide check above reads every file of the repository, this one included)
    present, missing, in_code = (f"docs/{n}.{'md'}" for n in ("present", "missing", "in_a_code_block"))
    (tmp_path / "docs").mkdir()
    (tmp_path / present).write_text("x")
    (tmp_path / "params").mkdir()
    (tmp_path / "params" / "a.yaml").write_text("x")
    (tmp_path / "README.md").write_text(
        f"See [it]({present}), `params/*.yaml`, `out/x/metrics.json` (generated), `<scenario>.yaml`.\n"
        f"But [that]({missing}) and `docs/MODELS.md` and `designs/*.yaml` are not there.\n"
        f"```\ncat {in_code}\n```\n"
    )
    bad = problems(tmp_path)
    assert len(bad) == 3, bad
    assert any(missing in b for b in bad) and any("docs/MODELS.md" in b for b in bad)
    assert any("designs/*.yaml" in b for b in bad)
