"""A real browser: headless Chromium loads the page, sees the canvas drawn, drags the mouse
and sees the image change, clicks a pixel and sees the tree fill in, and takes a
screenshot."""

from __future__ import annotations

import io

import numpy as np
import pytest
from browser import chromium_driver, wait_for
from PIL import Image

CANVAS_NOT_BLANK = """(() => { const c = document.getElementById('view');
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let s = 0; for (let i = 0; i < d.length; i += 4) s += d[i] + d[i + 1] + d[i + 2];
  return s > 0; })()"""
FINAL = "document.getElementById('view').dataset.pass === 'final'"
PIXELS = "document.getElementById('view').toDataURL('image/png')"


@pytest.fixture(scope="module")
def driver():
    d = chromium_driver()
    yield d
    d.quit()


def test_page_draws_drags_and_explains(server, driver, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    driver.get(server.url + "&size=320x240")
    wait_for(driver, "window.scanray && window.scanray.frames > 0")
    wait_for(driver, CANVAS_NOT_BLANK)
    wait_for(driver, FINAL)
    # the accelerator that ran, not the "auto" the menu shows: brute force, 2 spheres
    assert driver.execute_script("return document.getElementById('accel').value") == "auto"
    # (the statistics come in a message of their own, after the frame)
    wait_for(driver, "document.getElementById('stats').innerText.includes('accelerator\\tnone')")
    before = driver.execute_script("return " + PIXELS)
    canvas = driver.find_element(By.ID, "view")

    # drag: orbit; frames come from the rasteriser while moving, then the refinement
    n0 = driver.execute_script("return window.scanray.drawn.length")
    chain = ActionChains(driver).move_to_element(canvas).click_and_hold()
    for _ in range(6):
        chain = chain.move_by_offset(15, 3).pause(0.05)
    chain.release().perform()
    wait_for(driver, f"window.scanray.drawn.slice({n0}).some(d => d.moving)")
    wait_for(driver, f"window.scanray.drawn.slice({n0}).some(d => d.pass === 'final')")
    after = driver.execute_script("return " + PIXELS)
    assert after != before

    # click a pixel: the tree fills in, its rays are drawn, hovering highlights one
    ActionChains(driver).move_to_element_with_offset(canvas, 10, 20).click().perform()
    wait_for(driver, "document.querySelectorAll('#tree li').length > 0")
    tree = driver.find_element(By.ID, "tree")
    assert "primary" in tree.text
    assert driver.execute_script("return window.scanray.segments.length") >= 1
    node = tree.find_element(By.CSS_SELECTOR, "[data-row]")
    ActionChains(driver).move_to_element(node).perform()
    wait_for(driver, "window.scanray.hot >= 0", timeout=10)
    assert not driver.execute_script("return window.scanray.errors.length")

    shot = tmp_path / "viewer.png"
    driver.save_screenshot(str(shot))
    img = np.asarray(Image.open(io.BytesIO(shot.read_bytes())).convert("RGB"))
    assert img.shape[0] > 100 and img.std() > 10  # not a blank page
