"""A failing dashboard update says so in the messages and logs its traceback; a bad setting, a plain page."""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path

import ipywidgets as w
import ipywidgets.widgets.widget as widget_module
import pytest

from birs_gui.app import dashboard
from birs_gui.config import DashboardConfig
from birs_gui.guard import LOGGER, guarded_post, log_to_file, report_widget_errors
from birs_gui.state import DashboardState


def run_now(fn: Callable[[], None]) -> None:
    fn()


def test_an_update_that_raises_becomes_a_message_and_a_logged_traceback(tmp_path: Path) -> None:
    state = DashboardState()
    log = tmp_path / "dashboard.log"
    log_to_file(log)
    log_to_file(log)  # once is enough: the same file is not opened twice
    try:
        post = guarded_post(run_now, state.add_message)

        def broken() -> None:
            raise KeyError("room")

        post(broken)
        post(lambda: state.add_message("the next update is shown"))
    finally:
        for handler in [h for h in LOGGER.handlers if isinstance(h, logging.FileHandler)]:
            LOGGER.removeHandler(handler)
            handler.close()
    assert state.messages == [
        "the next update is shown",
        "the dashboard could not show an update (KeyError); see its log",
    ]
    text = log.read_text(encoding="utf-8")
    assert text.count("the dashboard could not show an update") == 1
    assert "Traceback" in text and "KeyError: 'room'" in text


def test_a_report_that_fails_too_is_only_logged(caplog: pytest.LogCaptureFixture) -> None:
    def report(_: str) -> None:
        raise RuntimeError("widgets closed")

    def broken() -> None:
        raise ValueError("bad pose")

    with caplog.at_level(logging.ERROR, logger="birs_gui"):
        guarded_post(run_now, report)(broken)
    assert [r.getMessage() for r in caplog.records] == [
        "the dashboard could not show an update",
        "reporting the failure failed too",
    ]


def test_a_button_whose_handler_raises_says_so_instead_of_a_traceback(
    caplog: pytest.LogCaptureFixture, monkeypatch: pytest.MonkeyPatch
) -> None:
    """ipywidgets hands a handler's exception to the shell's showtraceback: it becomes a message."""

    class Shell:
        def showtraceback(self) -> None:
            raise AssertionError("a traceback was shown")

    shell = Shell()
    messages: list[str] = []
    report_widget_errors(shell, messages.append)
    button = w.Button()

    def broken(_: object) -> None:
        raise ZeroDivisionError("weights")

    button.on_click(broken)
    monkeypatch.setattr(widget_module, "get_ipython", lambda: shell)  # as in a kernel
    with caplog.at_level(logging.ERROR, logger="birs_gui"):
        button.click()
    assert messages == ["the dashboard could not do that (ZeroDivisionError); see its log"]
    assert caplog.records[0].exc_info is not None


def test_a_setting_the_dashboard_cannot_use_is_a_plain_line_on_the_page(tmp_path: Path) -> None:
    page = dashboard(DashboardConfig(log=tmp_path / "no such folder" / "dashboard.log"))
    assert isinstance(page, w.HTML)
    assert "The dashboard cannot start:" in page.value
    assert "cannot write the dashboard&#x27;s log" in page.value
    assert "Traceback" not in page.value


def test_the_log_file_comes_from_the_environment(tmp_path: Path) -> None:
    config = DashboardConfig.from_env({"BIRS_DASHBOARD_LOG": str(tmp_path / "d.log")})
    assert config.log == tmp_path / "d.log"
