"""MkDocs hook of the documentation site (mkdocs.yml ``hooks:``; not a page of the site).

It does three things, each at build time from the repository as it is:

- **Links out of docs/.** The guide's pages link to files of the repository outside
  ``docs/`` (``../src/...``, ``../benchmarks/...``, ``../examples/...``), which are not pages
  of the site, so a strict build would call them broken. A relative link or image whose target
  resolves outside ``docs/`` to a file that exists in the repository is rewritten: to
  ``extra.source_url`` + its path when mkdocs.yml sets that (the repository's file browser,
  e.g. ``https://HOST/OWNER/uavintercept/blob/main``), otherwise to a copy of the file that
  the site carries under ``source/`` (so the site works offline, opened from disk). A link
  whose target exists nowhere is left alone, and the strict build fails on it as on any
  broken link; a link to a directory needs ``extra.source_url``.
- **The tutorial.** ``examples/tutorial.ipynb`` (one file, executed with its outputs stored)
  is the page ``tutorial.ipynb`` of the site; mkdocs-jupyter renders it.
- **The command line's reference.** The marker line ``CLI_MARKER`` of a page (in
  ``docs/reference/cli.md``) becomes the reference of every command, argument and option,
  generated from the click command of the typer app ``uavintercept.cli:app``
  (``typer.main.get_command``) with the help texts ``--help`` prints. (mkdocs-click does
  not fit: typer 0.29's commands are its vendored click's, whose options it does not list.)
"""

from __future__ import annotations

import html
import logging
import posixpath
import re
from pathlib import Path
from urllib.parse import unquote, urlsplit, urlunsplit
from xml.etree import ElementTree

from markdown import Extension
from markdown.treeprocessors import Treeprocessor
from mkdocs.plugins import event_priority
from mkdocs.structure.files import File, InclusionLevel

ROOT = Path(__file__).resolve().parents[2]  # the repository (docs/_hooks/ is two below)
SOURCE_DIR = "source"  # where the site carries copies of the files linked from the pages
NOTEBOOKS = (ROOT / "examples" / "tutorial.ipynb",)  # pages of the site, at their names
# pages rendered as plain Markdown renders them: the specification's status labels such as
# "[Huang 2011] [MEM]" are text, not the cross-references mkdocs-autorefs would take them for
PLAIN_PAGES = {"SPEC.md"}

log = logging.getLogger("mkdocs.hooks.uavintercept_docs")  # (a warning fails a strict build)
CLI_MARKER = "<!-- the command line's reference: generated here by the docs hook -->"

_state: dict = {"page": None, "docs_dir": None, "source_url": None}
_LINK = re.compile(r"\]\(\s*<?([^)\s>]+)")  # the target of a Markdown link or image


def _text(value: str) -> str:
    """Plain help text as Markdown text: HTML and Markdown's markup characters escaped."""
    value = html.escape(" ".join(value.split()), quote=False)
    return re.sub(r"([\\`*_\[\]|#])", r"\\\1", value)


def _params_table(title: str, rows: list[tuple[str, str]]) -> list[str]:
    if not rows:
        return []
    lines = [f"| {title} | description |", "| --- | --- |"]
    lines += [f"| `{name}` | {_text(help_text)} |" for name, help_text in rows]
    return [*lines, ""]


def _command_markdown(command, ctx, level: int) -> list[str]:
    """One command's section (its help, usage, arguments, options), then its subcommands'."""
    lines = [f"{'#' * level} `{ctx.command_path}`", ""]
    for paragraph in (command.help or command.short_help or "").split("\n\n"):
        if paragraph.strip():
            lines += [_text(paragraph), ""]
    usage = command.get_usage(ctx).removeprefix("Usage:").strip()
    lines += ["```text", usage, "```", ""]
    rows = {"argument": [], "option": []}
    for param in command.get_params(ctx):
        record = param.get_help_record(ctx)
        if getattr(param, "hidden", False) or record is None:
            continue
        rows.setdefault(param.param_type_name, []).append(record)
    lines += _params_table("argument", rows["argument"])
    lines += _params_table("option", rows["option"])
    names = command.list_commands(ctx) if hasattr(command, "list_commands") else []
    subs = [(name, command.get_command(ctx, name)) for name in names]
    subs = [(name, sub) for name, sub in subs if sub is not None and not sub.hidden]
    if subs:
        lines += ["| command | what it does |", "| --- | --- |"]
        for name, sub in subs:
            anchor = re.sub(r"[^a-z0-9]+", "-", f"{ctx.command_path} {name}".lower()).strip("-")
            lines.append(f"| [`{name}`](#{anchor}) | {_text(sub.get_short_help_str(200))} |")
        lines.append("")
        for name, sub in subs:
            sub_ctx = sub.make_context(name, [], parent=ctx, resilient_parsing=True)
            lines += _command_markdown(sub, sub_ctx, min(level + 1, 4))
    return lines


def cli_markdown(prog_name: str = "uavintercept") -> str:
    """The reference of every command of the CLI, from the typer app itself.

    Walks the click command of ``uavintercept.cli:app`` (``typer.main.get_command``) in the
    order ``--help`` lists the commands and writes, for each, its help, its usage line and its
    arguments and options with the help ``--help`` prints for them (defaults and ranges
    included), so the page is what the CLI says.
    """
    import typer

    from uavintercept.cli import app

    command = typer.main.get_command(app)
    ctx = command.make_context(prog_name, [], resilient_parsing=True)
    return "\n".join(_command_markdown(command, ctx, 2))


def _resolve(base: Path, url: str) -> tuple[Path, str] | None:
    """The path a relative link written in a file of folder ``base`` names, and its anchor;
    None for a link with a scheme (``https:``, ``data:``), an absolute one or an anchor alone."""
    scheme, netloc, path, _query, anchor = urlsplit(url)
    if scheme or netloc or not path or path.startswith(("/", "\\")):
        return None
    return (base / unquote(path)).resolve(), anchor


def outside_target(page_src: str, url: str, docs_dir: Path) -> tuple[Path, str] | None:
    """The repository file or directory a page's relative link points to outside docs/.

    Args:
        page_src: the page's path inside docs/ (``performance.md``).
        url: the link as written (``../benchmarks/run.py#L10``).
        docs_dir: the docs directory.

    Returns:
        (the target's path relative to the repository, the link's anchor), or None for a link
        that is not relative, that stays inside docs/, or whose target does not exist.
    """
    found = _resolve(docs_dir / posixpath.dirname(page_src), url)
    return _outside(found, docs_dir)


def _outside(found: tuple[Path, str] | None, docs_dir: Path) -> tuple[Path, str] | None:
    if found is None:
        return None
    target, anchor = found
    root = docs_dir.resolve().parent
    if target.is_relative_to(docs_dir.resolve()) or not target.is_relative_to(root):
        return None
    if not target.exists():
        return None
    return target.relative_to(root), anchor


def _site_uri(rel: Path) -> str | None:
    """Where the site serves repository file ``rel`` (a path inside docs/, as MkDocs's files
    are named), or None where the link must go to ``extra.source_url``."""
    for notebook in NOTEBOOKS:  # the tutorial is a page of the site
        if ROOT / rel == notebook:
            return notebook.name
    if _state["source_url"]:
        return None
    return posixpath.join(SOURCE_DIR, rel.as_posix())


def _source_url(rel: Path, anchor: str) -> str:
    return urlunsplit(("", "", f"{_state['source_url'].rstrip('/')}/{rel.as_posix()}", "", anchor))


def rewritten(page_src: str, url: str) -> str:
    """The link ``url`` of page ``page_src`` as the site serves it (unchanged unless outside)."""
    found = outside_target(page_src, url, _state["docs_dir"])
    if found is None:
        return url
    rel, anchor = found
    if (ROOT / rel).is_dir() and not _state["source_url"]:
        raise ValueError(
            f"{page_src}: the link {url!r} names a directory outside docs/; set extra.source_url "
            "in mkdocs.yml to link to the repository, or link to a file"
        )
    uri = _site_uri(rel)
    if uri is None:
        return _source_url(rel, anchor)
    # a docs-relative link to the page or the copy, which MkDocs then resolves and checks
    here = posixpath.dirname(page_src) or "."
    return urlunsplit(("", "", posixpath.relpath(uri, here), "", anchor))


def notebook_links(content: str, notebook: Path, page, files) -> str:
    """A notebook page's HTML with its links made the site's.

    The notebook's Markdown links are written from ``examples/`` (``../docs/model.md``), so that
    they work where the notebook is read on its own; mkdocs-jupyter's HTML leaves them alone,
    and MkDocs does not check them. Each relative link becomes the URL of the page or file it
    names, and one that names nothing is a warning (an error of the strict build).
    """
    docs_dir = _state["docs_dir"].resolve()

    def replace(found: re.Match) -> str:
        attribute, url = found.group(1), html.unescape(found.group(2))
        target = _resolve(notebook.parent, url)
        if target is None:
            return found.group(0)
        path, anchor = target
        if path.is_relative_to(docs_dir):
            uri, rel = path.relative_to(docs_dir).as_posix(), None
        elif path.is_relative_to(ROOT) and path.exists():
            rel = path.relative_to(ROOT)
            uri = _site_uri(rel)
        else:
            uri, rel = None, None
        if uri is None and rel is not None:
            new = _source_url(rel, anchor)
        else:
            file = files.get_file_from_path(uri) if uri else None
            if file is None:
                log.warning(f"{notebook.relative_to(ROOT)}: the link {url!r} names no page or file")
                return found.group(0)
            new = urlunsplit(("", "", file.url_relative_to(page.file), "", anchor))
        return f'{attribute}="{html.escape(new)}"'

    return re.sub(r'\b(href|src)="([^"]*)"', replace, content)


class _OutsideLinks(Treeprocessor):
    """Rewrites links and images out of docs/ before MkDocs checks them (priority > relpath)."""

    def run(self, root: ElementTree.Element) -> None:
        page = _state["page"]
        if page is None:
            return
        for element in root.iter():
            key = {"a": "href", "img": "src"}.get(element.tag)
            if key and element.get(key):
                element.set(key, rewritten(page, element.get(key)))


class OutsideLinksExtension(Extension):
    """Registers the link rewriter; on the plain pages, takes autorefs' reference pattern out."""

    def extendMarkdown(self, md) -> None:  # noqa: N802 (Markdown's name)
        md.treeprocessors.register(_OutsideLinks(md), "uavintercept_outside_links", 1)
        if _state["page"] in PLAIN_PAGES:  # (MkDocs makes a Markdown for each page it renders)
            md.inlinePatterns.deregister("mkdocs-autorefs", strict=False)


@event_priority(-100)  # after mkdocs-autorefs adds its extension (which ours may take out)
def on_config(config):
    _state["docs_dir"] = Path(config.docs_dir)
    _state["source_url"] = (config.extra or {}).get("source_url") or None
    config.markdown_extensions.append(OutsideLinksExtension())
    return config


@event_priority(100)  # before mkdocs-jupyter's on_files, which takes the notebook up
def on_files(files, config):
    for path in NOTEBOOKS:  # (a File of its own folder: mkdocs-jupyter
        files.append(  # wraps it and reads it again from src_dir)
            File(
                path.name,
                src_dir=str(path.parent),
                dest_dir=config.site_dir,
                use_directory_urls=config.use_directory_urls,
            )
        )
    if _state["source_url"]:
        return files
    # the copies the rewritten links point to (a generous scan: a path only shown in a code
    # block is copied too, which is harmless); the pages' links, and the notebooks'
    docs_dir = Path(config.docs_dir)
    sources = [
        (Path(f.abs_src_path).parent, Path(f.abs_src_path))
        for f in files
        if f.src_uri.endswith(".md") and f.abs_src_path is not None
    ]
    sources += [(path.parent, path) for path in NOTEBOOKS]
    copied = set()
    for base, source in sources:
        for url in _LINK.findall(source.read_text(encoding="utf-8")):
            found = _outside(_resolve(base, url), docs_dir)
            if found is None or (ROOT / found[0]).is_dir() or found[0] in copied:
                continue
            if ROOT / found[0] in NOTEBOOKS:
                continue
            copied.add(found[0])
            files.append(
                File.generated(
                    config,
                    posixpath.join(SOURCE_DIR, found[0].as_posix()),
                    abs_src_path=str(ROOT / found[0]),
                    inclusion=InclusionLevel.NOT_IN_NAV,
                )
            )
    return files


def on_page_markdown(markdown, page, config, files):
    _state["page"] = page.file.src_uri
    if CLI_MARKER in markdown:
        markdown = markdown.replace(CLI_MARKER, cli_markdown())
    return markdown


def on_page_content(html_text, page, config, files):
    source = page.file.abs_src_path
    for notebook in NOTEBOOKS:
        if source is not None and Path(source).resolve() == notebook.resolve():
            return notebook_links(html_text, notebook, page, files)
    return html_text
