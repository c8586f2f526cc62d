"""Open a replay page in headless Chromium with the network cut off (its tests and benchmark).

Debian's ``chromium`` (``/usr/bin/chromium``) driven by Playwright for Python (the ``browser``
extra); Playwright's own browser downloads are not used. Every request the page makes is
routed here, recorded, and refused unless it is the page file itself, so a page that reached
for anything else would both fail to get it and show it in ``PageLog.requests``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
)


@dataclass
class PageLog:
    """What a page did: every request (url, allowed), console messages and uncaught errors."""

    page_url: str
    requests: list[tuple[str, bool]] = field(default_factory=list)
    console: list[tuple[str, str]] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)

    def route(self, route) -> None:
        """Playwright route handler: let the page file through, refuse everything else."""
        url = route.request.url
        allowed = url.split("#")[0] == self.page_url
        self.requests.append((url, allowed))
        if allowed:
            route.continue_()
        else:
            route.abort("blockedbyclient")

    def console_errors(self) -> list[str]:
        """Console messages of type error, and uncaught page errors."""
        return [text for kind, text in self.console if kind == "error"] + self.errors


def launch_chromium(playwright):
    """Debian's Chromium, headless, through a started ``sync_playwright()``.

    Raises:
        FileNotFoundError: ``/usr/bin/chromium`` is missing (``apt-get install chromium``).
    """
    if not Path(CHROMIUM).is_file():
        raise FileNotFoundError(f"{CHROMIUM}: not installed; apt-get install -y chromium")
    return playwright.chromium.launch(executable_path=CHROMIUM, args=list(CHROMIUM_ARGS))


def open_offline(
    browser,
    path: Path | str,
    *,
    width: int = 1400,
    height: int = 900,
    hash: str = "",
    replay: bool = True,
):
    """A new page in its own context showing ``path`` (``#hash`` appended), network refused.

    Args:
        browser: from ``launch_chromium``.
        path: the HTML file.
        width, height: the viewport, CSS pixels.
        hash: the URL fragment (the replay reads ``episode=E&step=K``).
        replay: check that the replay page's script has started (``window.uavReplay``).

    Returns:
        (page, log): the Playwright page, loaded, and its ``PageLog``.
    """
    url = Path(path).resolve().as_uri()
    log = PageLog(page_url=url)
    context = browser.new_context(
        viewport={"width": width, "height": height}, service_workers="block"
    )
    context.route("**/*", log.route)
    page = context.new_page()
    page.on("console", lambda message: log.console.append((message.type, message.text)))
    page.on("pageerror", lambda error: log.errors.append(str(error)))
    page.goto(url + (f"#{hash}" if hash else ""))
    # the page's script runs before the load event that goto waits for
    if replay and page.evaluate("typeof window.uavReplay") != "object":
        raise RuntimeError(f"{path}: the replay did not start: {log.console_errors()}")
    return page, log
