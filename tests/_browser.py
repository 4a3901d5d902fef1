"""A real browser for the page tests: Debian's headless Chromium driven by selenium through chromedriver.

Never downloads a browser or a driver: both come from apt (``.ci/run`` installs them when missing).
Where they are missing the browser tests skip, except under CI (CI set), where they fail: a CI
run must not pass without having opened a page.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"

#: Headless, as root, and quiet on the network: without the background-networking flags Chromium
#: opens connections of its own (updates, sync), which are not the page's and are refused here.
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-default-apps", "--disable-extensions", "--mute-audio", "--hide-scrollbars")

#: Schemes a page may load from without the network.
LOCAL_SCHEMES = ("file:", "data:", "blob:", "about:", "chrome:", "chrome-error:", "devtools:")


def missing() -> str | None:
    """Why no browser can run here, or None."""
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install -e '.[test]')"
    for path in (CHROMIUM, CHROMEDRIVER):
        if not os.path.exists(path):
            return f"{path} not found (apt-get install chromium chromium-driver)"
    return None


def start(width: int = 1100, height: int = 760):
    """A new headless Chromium session (fresh profile) logging console messages and network events."""
    why = missing()
    if why:
        if os.environ.get("CI"):
            pytest.fail(f"browser tests need Chromium under CI: {why}")
        pytest.skip(why)
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in FLAGS:
        opts.add_argument(flag)
    opts.add_argument(f"--window-size={width},{height}")
    profile = tempfile.mkdtemp(prefix="poe2dh-chromium-")
    opts.add_argument(f"--user-data-dir={profile}")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    driver = webdriver.Chrome(options=opts, service=Service(CHROMEDRIVER))
    driver.set_page_load_timeout(120)
    driver._poe2dh_profile = profile
    return driver


def stop(driver) -> None:
    profile = getattr(driver, "_poe2dh_profile", None)
    driver.quit()
    if profile:
        shutil.rmtree(profile, ignore_errors=True)


def wait_rendered(driver, count: int = 1, timeout: float = 60.0) -> None:
    """Until the page's view has been drawn at least count times (body[data-rendered])."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        n = driver.execute_script("return Number(document.body && document.body.getAttribute('data-rendered') || 0)")
        if n >= count:
            return
        time.sleep(0.02)
    raise AssertionError(f"the page was not drawn within {timeout} s; console: {console(driver)}")


def open_page(driver, path, fragment: str = "", link: bool = False) -> float:
    """Load a local page, set its #fragment, and wait for its drawing; seconds taken.

    Every page is copied to one address first (a page is one self-contained file: it works anywhere),
    so Chromium compiles the inline plotly.js once per session (its code cache is per address, the
    fragment included), not once per page: 2-4 s less a page on a loaded 2-core machine.  The
    fragment is then set as a new #q (the page's hashchange); ``link`` loads the address with the
    fragment instead, as a shared link opens.  The page already open only changes its #q.
    """
    t0 = time.time()
    source = os.path.abspath(path)
    if getattr(driver, "_poe2dh_open", None) == source and fragment and not link:
        set_fragment(driver, fragment)
        return time.time() - t0
    here = os.path.join(driver._poe2dh_profile, "page.html")
    shutil.copyfile(source, here)
    driver.get("about:blank")
    driver.get(f"file://{here}" + (fragment if link else ""))
    driver._poe2dh_open = source
    wait_rendered(driver)
    if fragment and not link:
        set_fragment(driver, fragment)
    return time.time() - t0


def rendered(driver) -> int:
    return int(driver.execute_script("return Number(document.body.getAttribute('data-rendered') || 0)"))


def set_fragment(driver, fragment: str) -> None:
    """A new #fragment on the open page (no reload: the page's hashchange), then its next drawing."""
    n = rendered(driver)
    driver.execute_script("window.location.hash = arguments[0];", fragment)
    wait_rendered(driver, n + 1)


def console(driver) -> list[dict]:
    """Console entries since the last call (selenium hands each one out once)."""
    return driver.get_log("browser")


def errors(driver) -> list[str]:
    """The JavaScript errors (SEVERE console entries: exceptions, console.error, failed loads) since the last call."""
    return [e["message"] for e in console(driver) if e["level"] == "SEVERE"]


def requests(driver) -> list[str]:
    """URLs the browser requested since the last call (the DevTools network events of the performance log)."""
    out = []
    for entry in driver.get_log("performance"):
        msg = json.loads(entry["message"])["message"]
        if msg["method"] == "Network.requestWillBeSent":
            out.append(msg["params"]["request"]["url"])
        elif msg["method"] == "Network.webSocketCreated":
            out.append(msg["params"]["url"])
    return out


def remote(urls) -> list[str]:
    """The URLs that would need the network (not a local file, data or blob)."""
    return [u for u in urls if not u.startswith(LOCAL_SCHEMES)]


def pose(driver, element_id: str = "tool-pose") -> np.ndarray:
    """The 4x4 matrix a page shows in an element (16 numbers as text)."""
    text = driver.find_element("id", element_id).text
    vals = [float(t) for t in text.split()]
    assert len(vals) == 16, text
    return np.array(vals).reshape(4, 4)


def screenshot(driver) -> np.ndarray:
    """The viewport as an (h, w, 3) uint8 RGB array."""
    import io

    from PIL import Image

    png = driver.get_screenshot_as_png()
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
