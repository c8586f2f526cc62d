"""The documentation site (issue 29): mkdocs.yml, its hook, the API reference's coverage.

The quick tests read the files: every public name has its entry in the API reference, every
page of docs/ is in the nav (and every nav entry exists), the hook's link rewriting and the
griffe extension do what they say, and the CLI's page lists every command. The slow test
builds the site strictly, as ``.ci/run`` does, and looks at what the pages show. Those that
need MkDocs skip without the ``docs`` extra.
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest
import typer

import uavintercept
from uavintercept.cli import app

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
HOOKS = DOCS / "_hooks"
REFERENCE = DOCS / "reference"


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(f"_site_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _nav_pages() -> list[str]:
    """The pages of mkdocs.yml's nav, read as text (its tags need no YAML loader)."""
    nav = (ROOT / "mkdocs.yml").read_text().split("\nnav:\n", 1)[1]
    return re.findall(r"^\s+- (?:[^:\n]+: )?(\S+\.(?:md|ipynb))\s*$", nav, flags=re.M)


def _directives() -> set[str]:
    text = "\n".join(p.read_text() for p in REFERENCE.glob("*.md"))
    return set(re.findall(r"^::: (\S+)", text, flags=re.M))


def test_every_public_name_has_its_entry_in_the_api_reference():
    documented = _directives()
    missing = [n for n in uavintercept.__all__ if f"uavintercept.{n}" not in documented]
    assert not missing, f"add '::: uavintercept.NAME' to a page of docs/reference/: {missing}"


def test_the_envs_and_testing_modules_are_documented():
    documented = _directives()
    envs = ast_all(ROOT / "src/uavintercept/envs/__init__.py")
    for name in envs:
        assert any(d.endswith(f".{name}") and ".envs." in d for d in documented), name
    assert "uavintercept.testing.check_strategy" in documented
    assert "uavintercept.testing.StrategyCheckError" in documented


def ast_all(path: Path) -> list[str]:
    import ast

    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(
            isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets
        ):
            return list(ast.literal_eval(node.value))
    raise AssertionError(f"{path}: no __all__")


def test_every_page_is_in_the_nav_and_every_nav_entry_exists():
    nav = _nav_pages()
    pages = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md") if "_hooks" not in p.parts}
    pages.add("tutorial.ipynb")  # examples/tutorial.ipynb, a page through the hook
    assert sorted(pages - set(nav)) == [], "add these pages to mkdocs.yml's nav"
    assert sorted(set(nav) - pages) == [], "the nav names pages that do not exist"
    assert len(nav) == len(set(nav))


def test_the_cli_page_is_generated_from_every_command():
    pytest.importorskip("mkdocs")
    hook = _load(HOOKS / "uavintercept_docs.py")
    assert hook.CLI_MARKER in (REFERENCE / "cli.md").read_text()
    page = hook.cli_markdown()

    def walk(command, ctx) -> None:
        assert f"`{ctx.command_path}`" in page, ctx.command_path
        for name in getattr(command, "list_commands", lambda _ctx: [])(ctx):
            sub = command.get_command(ctx, name)
            if sub is not None and not sub.hidden:
                walk(sub, sub.make_context(name, [], parent=ctx, resilient_parsing=True))

    root = typer.main.get_command(app)
    walk(root, root.make_context("uavintercept", [], resilient_parsing=True))
    # the options with the help --help prints for them, defaults included
    assert "`--episodes <int range>`" in page and "\\[default: 1; 1&lt;=x&lt;=10000000\\]" in page
    assert "results/&lt;scenario name&gt;" in page  # text, not an HTML tag


def test_links_out_of_docs_go_to_the_repository_files(tmp_path):
    pytest.importorskip("mkdocs")
    hook = _load(HOOKS / "uavintercept_docs.py")
    docs = hook.ROOT / "docs"
    hook._state.update(docs_dir=docs, source_url=None)
    # a file of the repository outside docs/: the site's copy under source/
    assert hook.rewritten("performance.md", "../benchmarks/run.py#L3") == (
        "source/benchmarks/run.py#L3"
    )
    assert hook.rewritten("reference/cli.md", "../../src/uavintercept/cli/__init__.py") == (
        "../source/src/uavintercept/cli/__init__.py"
    )
    # the tutorial is a page; links inside docs/, external ones and missing files stay as written
    assert hook.rewritten("index.md", "../examples/tutorial.ipynb") == "tutorial.ipynb"
    for url in ("model.md#limits", "https://example.org/a.py", "#here", "../no-such-file.py"):
        assert hook.rewritten("index.md", url) == url
    with pytest.raises(ValueError, match="directory"):
        hook.rewritten("index.md", "../examples/plugin/")
    # with extra.source_url set, to the repository's file browser instead
    hook._state.update(source_url="https://example.org/u/blob/main/")
    assert hook.rewritten("performance.md", "../benchmarks/run.py") == (
        "https://example.org/u/blob/main/benchmarks/run.py"
    )
    assert hook.rewritten("index.md", "../examples/plugin/") == (
        "https://example.org/u/blob/main/examples/plugin"
    )


def test_shared_docstring_entries_get_one_entry_per_name():
    pytest.importorskip("griffe")
    ext = _load(HOOKS / "griffe_docstrings.py")
    text = """Run it.

Args:
    scenario: the scenario.
    attacker, defenders: strategies overriding
        the scenario's.
    one, two, three,
        four: as InterceptEnv.

Returns:
    a, b: not a parameters section, left alone.
"""
    out = ext.split_shared_entries(text)
    assert "    attacker: strategies overriding\n        the scenario's.\n" in out
    assert "    defenders: strategies overriding\n        the scenario's.\n" in out
    for name in ("one", "two", "three", "four"):
        assert f"    {name}: as InterceptEnv.\n" in out
    assert "    a, b: not a parameters section" in out
    assert ext.plain_roles(":class:`~uavintercept.envs.single.InterceptEnv` and :func:`f`") == (
        "``InterceptEnv`` and ``f``"
    )


@pytest.mark.slow
def test_the_site_builds_strictly_and_shows_the_api(tmp_path):
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    site = tmp_path / "site"
    done = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={"NO_MKDOCS_2_WARNING": "1", **_env()},
        timeout=300,
    )
    assert done.returncode == 0, done.stderr[-4000:]
    running = (site / "reference/running.html").read_text()
    # simulate's parameters, with their types, defaults and the units the docstring gives
    assert 'id="uavintercept.simulate"' in running
    for word in ("episodes", "batch_size", "trajectories_to", "SeedSequence", "Raises"):
        assert word in running, word
    views = (site / "reference/views.html").read_text()
    assert "(B, N, 2) km" in views and "(B, M) bool" in views  # shapes and units
    geometry = (site / "reference/geometry.html").read_text()
    assert 'id="uavintercept.vo_heading"' in geometry and "km/s" in geometry
    cli = (site / "reference/cli.html").read_text()
    assert "uavintercept sweep" in cli and "--episodes" in cli
    tutorial = (site / "tutorial.html").read_text()
    assert tutorial.count("data:image/png;base64") >= 5  # the stored figures
    assert 'href="../docs/' not in tutorial  # its links are the site's
    spec = (site / "SPEC.html").read_text()
    assert "[Huang 2011; Zhou 2016] [MEM]" in spec  # rendered as written
    # opened from disk (site/index.html): every link names a file, not a folder, and the pages
    # load nothing from outside the site
    for page in site.rglob("*.html"):
        if page.name == "404.html":  # (served only: its links are from the site's root)
            continue
        text = page.read_text()
        folders = [u for u in re.findall(r'href="([^"#:]*/)"', text) if not u.startswith("//")]
        assert not folders, f"{page.relative_to(site)}: links to folders {folders[:3]}"
        assert "fonts.googleapis.com" not in text, page.relative_to(site)


def _env() -> dict:
    import os

    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(ROOT / "src"), env.get("PYTHONPATH", "")) if p
    )
    return env
