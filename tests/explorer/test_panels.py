"""The Lab's panels in the browser: type a class can read, button hints that appear, planet and model in reach."""

from __future__ import annotations

import pytest
from explorer_page import choose, control, open_explorer, settle

pytestmark = pytest.mark.browser

SMALLEST_TEXT_PX = 15.0  # the Lab's body text, at 1280 x 720 and above
TEXT_SIZES = """() => {
  const sizes = [];
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let node; (node = walker.nextNode()); ) {
    const element = node.parentElement;
    if (!node.textContent.trim() || !element || element.closest('style, .mantine-Notification-root')) continue;
    const box = element.getBoundingClientRect();
    if (box.width && box.height) sizes.push([parseFloat(getComputedStyle(element).fontSize), node.textContent.trim()]);
  }
  return sizes;
}"""


@pytest.mark.parametrize("size", [(1280, 720), (1400, 900)])
def test_the_panels_text_reads_on_a_projector(fresh, page, size):
    page.set_viewport_size({"width": size[0], "height": size[1]})
    open_explorer(page, fresh)
    small = [(px, text[:40]) for px, text in page.evaluate(TEXT_SIZES) if px < SMALLEST_TEXT_PX and text != "Connected"]
    assert not small  # body text was 12.95 px, tabs 12.6 px
    assert float(control(page, "Preset").evaluate("e => parseFloat(getComputedStyle(e).fontSize)")) >= 15.0  # was 11


def test_a_buttons_hint_appears_when_the_pointer_rests_on_it(fresh, page):
    open_explorer(page, fresh)
    button = page.get_by_role("button", name="Trim alpha0")
    button.hover()
    hint = "b => getComputedStyle(b, '::after')"
    button.evaluate(  # the hint fades in after 0.4 s, as viser's tooltips do: wait for the browser to show it
        f"b => new Promise(done => {{ const shown = () => ({hint})(b).opacity === '1' ? done() : "
        "requestAnimationFrame(shown); shown(); })"
    )
    assert "find the starting angle alpha0 that ends in the target orbit" in button.evaluate(
        f"b => ({hint})(b).content"
    )


def test_planet_and_model_are_one_folder_deep_and_a_planet_change_says_so(fresh, page):
    open_explorer(page, fresh)
    assert control(page, "Planet").is_visible() and control(page, "Model").is_visible()  # Advanced stays closed
    assert "made for Mars" in fresh.controls.description.content
    choose(page, "Planet", "Venus")
    settle(page, fresh, lambda app: app.maneuver.planet == "Venus")
    text = fresh.controls.description.content
    assert "was made for Mars; it is now flown at **Venus**" in text and "Published rigid-model optimum" not in text
