"""The package as a user installs it: ``pip install .`` into a new virtual environment, then
``tandem-ride serve`` from a folder outside the checkout serves the working dashboard.

Its own xdist group: the install (~45 s) runs beside the other browser tests, not after them.
"""

from __future__ import annotations

import os
import subprocess

import pytest
from playwright.sync_api import Page

from conftest import outside_checkout
from test_dashboard_browser import (
    FIRST_TAB_FIGURES, PageWatch, assert_clean_log, open_dashboard, slider_resolves_and_play_animates, wait_plots_drawn,
    wait_server_idle,
)

pytestmark = [pytest.mark.browser, pytest.mark.xdist_group("install")]


def test_the_installed_package_serves_the_working_dashboard(page: Page, installed_server):
    """The first tab draws, a slider re-solves, Play animates the side view (its script is package data), and
    no page error, failed request or server traceback appears."""
    watch = PageWatch(page)
    open_dashboard(page, installed_server.url)
    drawn = [f for f in wait_plots_drawn(page) if f["drawn"] > 0]
    assert len(drawn) >= FIRST_TAB_FIGURES, f"{len(drawn)} figures drew"
    wait_server_idle(page)
    slider_resolves_and_play_animates(page)
    page.wait_for_timeout(300)  # late console messages
    watch.check()
    assert_clean_log(installed_server)
    assert "skipped" not in installed_server.log_text(), installed_server.log_text()[-2000:]


def test_the_installed_command_line_runs_the_model(installed_venv, tmp_path):
    """``tandem-ride modes`` of the installed package, outside the checkout, and its message for a bad value."""
    run = dict(capture_output=True, text=True, cwd=tmp_path, env=outside_checkout(os.environ), timeout=120)
    modes = subprocess.run([str(installed_venv / "bin" / "tandem-ride"), "modes", "--variant", "9dof"], **run)
    assert modes.returncode == 0, modes.stderr
    assert "walk" in modes.stdout and "Hz" in modes.stdout, modes.stdout
    bad = subprocess.run([str(installed_venv / "bin" / "tandem-ride"), "simulate", "--variant", "8dof", "--speed", "-3"],
                         **run)
    assert bad.returncode == 2 and "speed must be in" in bad.stderr, bad.stderr
