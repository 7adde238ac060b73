"""Heating in the browser: the Heating switch, the tether coloured by temperature and the Temperature tab."""

from __future__ import annotations

import pytest
from explorer_page import choose, control, open_advanced, open_explorer, settle

pytestmark = pytest.mark.browser


def test_heating_colours_the_tether_by_temperature_and_adds_its_tab(fresh, page):
    open_explorer(page, fresh)
    open_advanced(page)
    control(page, "Heating").click()
    settle(page, fresh, lambda app: app.result is not None and app.result.summary.heated)
    page.wait_for_selector("text=/tether temperature/", timeout=20_000)
    choose(page, "Tether colour", "temperature")
    page.get_by_text("Tether colour = temperature").wait_for(timeout=20_000)
    assert page.get_by_text("673 K (service limit)").count() == 1
    page.get_by_role("tab", name="Temperature", exact=True).click()
    chart = page.locator(".uplot .u-title").filter(has_text="Tether temperature")
    chart.first.wait_for(state="visible", timeout=10_000)
    choose(page, "Tether colour", "tension")
    page.get_by_text("Tether colour = tension").wait_for(timeout=20_000)
