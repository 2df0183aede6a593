"""Headless Chromium driven by Selenium, for the viewer's browser test and benchmark.

Debian's ``chromium`` and ``chromium-driver`` packages (``.ci/run`` installs them when
missing); no driver is downloaded.
"""

from __future__ import annotations

import shutil

CHROMIUM = ("chromium", "chromium-browser", "google-chrome")


def chromium_driver(width: int = 1280, height: int = 800):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    driver_path = shutil.which("chromedriver")
    browser = next((shutil.which(b) for b in CHROMIUM if shutil.which(b)), None)
    if driver_path is None or browser is None:
        raise RuntimeError("headless Chromium is needed: apt-get install chromium "
                           "chromium-driver (.ci/run does this)")
    opts = webdriver.ChromeOptions()
    opts.binary_location = browser
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu",
              f"--window-size={width},{height}", "--hide-scrollbars"):
        opts.add_argument(a)
    return webdriver.Chrome(service=Service(executable_path=driver_path), options=opts)


def wait_for(driver, script: str, timeout: float = 120.0):
    """Poll the JavaScript expression ``script`` until it is truthy; its value."""
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.05).until(
        lambda d: d.execute_script("return " + script))
