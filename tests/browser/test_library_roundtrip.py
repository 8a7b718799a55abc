"""The Library in headless Chromium: a population's round trip (upload, download the same file), a second
upload of it, rename, a new evolution condition, delete (asked first), and the new row picked and
scrolled into view."""

from __future__ import annotations

import shutil
import time
from pathlib import Path

import pytest
from conftest import random_genome
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys

from selfcause.genomes.files import parse_population_text, save_population
from selfcause.genomes.types import Population
from selfcause.library import Library

from .helpers import click, console_errors, open_page, text, wait_for

pytestmark = pytest.mark.browser

ROW_VISIBLE_JS = """
const box = document.getElementById('lib-table'), row = box.querySelector('tr.selected');
if (!row) { return null; }
const b = box.getBoundingClientRect(), r = row.getBoundingClientRect();
return {top: r.top - b.top, bottom: r.bottom - b.top, height: box.clientHeight, scrolled: box.scrollTop,
        text: row.innerText};
"""


def upload(br, path):
    br.driver.find_element(By.CSS_SELECTOR, "#lib-upload input[type=file]").send_keys(str(path))


def downloaded(folder: Path, name: str, timeout: float = 20.0) -> Path:
    deadline = time.monotonic() + timeout
    path = folder / name
    while time.monotonic() < deadline:
        if path.is_file() and not list(folder.glob("*.crdownload")):
            return path
        time.sleep(0.1)
    raise AssertionError(f"no download {name}; the folder holds {sorted(p.name for p in folder.iterdir())}")


def test_a_population_round_trip_duplicate_rename_and_delete(br, app_dirs, tmp_path):
    library = Library(app_dirs["data"], app_dirs["home"])
    fillers = [library.add_solution(random_genome(500 + i, name=f"filler {i}"), "evolved", "test filler")
               for i in range(14)]  # enough rows that the new one is below the table box's fold
    meta = {"name": "class run 7", "condition": {"interference": "squared", "lam": 0.5, "duration": 20.0},
            "seed": 7, "generations": 30, "note": "Maya's group", "fitness": [1.25, 2.5, 3.75, 5.0]}
    original = Population([random_genome(700 + i, name=f"kid-{i}") for i in range(4)], meta=meta)
    path = tmp_path / "class-upload.json"
    save_population(path, original)

    open_page(br, "/library")
    br.wait_for_element_by_css_selector("#lib-table")
    upload(br, path)
    note = br.wait_for_element_by_css_selector("#lib-upload-message .message-info")
    assert "Stored class-upload.json (4 genomes, named class run 7) as uploaded-" in note.text
    sid = note.text.split(" as ")[-1].rstrip(".")
    row = wait_for(lambda: (r := br.driver.execute_script(ROW_VISIBLE_JS)) and "class run 7" in r["text"]
                   and r, what="the new row marked")
    wait_for(lambda: (r := br.driver.execute_script(ROW_VISIBLE_JS))["scrolled"] > 0
             and r["top"] >= 0 and r["bottom"] <= r["height"], what="the new row scrolled into view")
    assert "squared, λ = 0.5, T = 20" in row["text"]
    assert "1.250 at T = 20" in row["text"]
    button = br.find_element("#lib-download-button")
    wait_for(lambda: button.text == "Download the population (4 genomes)", what="the download label")

    click(br, "#lib-download-button")
    back = parse_population_text(downloaded(Path(br.download_path), "class-run-7.json").read_bytes())
    assert back == original
    assert back.meta == original.meta
    assert [g.name for g in back] == ["kid-0", "kid-1", "kid-2", "kid-3"]

    copy = tmp_path / "same again.json"
    shutil.copyfile(path, copy)
    upload(br, copy)
    warning = br.wait_for_element_by_css_selector("#lib-upload-message .message-warning")
    assert f"already in the library as class run 7 (uploaded, {sid}); nothing stored" in warning.text
    assert [s.id for s in library.solutions() if s.name == "class run 7"] == [sid]  # one entry, not two

    name_box = br.find_element("#lib-rename-name")
    name_box.send_keys(Keys.CONTROL, "a")
    name_box.send_keys(Keys.DELETE)
    name_box.send_keys("Maya's squared")
    click(br, "#lib-rename")
    wait_for(lambda: "Renamed" in text(br, "#lib-message"), what="the rename message")
    wait_for(lambda: "Maya's squared" in br.find_element("#lib-table").text, what="the new name in the table")
    assert library.get(sid).name == "Maya's squared"

    assert br.find_element("#lib-cond-duration").get_attribute("value") == "20"  # the recorded condition
    duration = br.find_element("#lib-cond-duration")
    duration.send_keys(Keys.CONTROL, "a")
    duration.send_keys("30")
    click(br, "#lib-set-condition")
    wait_for(lambda: "now recorded as evolved under squared, λ = 0.5, T = 30" in text(br, "#lib-message"),
             what="the condition message")
    wait_for(lambda: "squared, λ = 0.5, T = 30" in br.find_element("#lib-table").text, what="T = 30 listed")
    assert library.get(sid).evolution_duration == 30.0

    click(br, "#lib-delete")  # the browser asks first; "Cancel" keeps it
    dialog = wait_for(lambda: _alert(br), what="the browser's question")
    assert f"Delete Maya's squared ({sid}) from the library?" in dialog.text
    assert "cannot be undone" in dialog.text
    dialog.dismiss()
    assert (app_dirs["home"] / "library" / f"{sid}.json").exists()
    assert "Deleted" not in text(br, "#lib-message")
    click(br, "#lib-delete")
    wait_for(lambda: _alert(br), what="the browser's question again").accept()
    wait_for(lambda: "Deleted Maya's squared" in text(br, "#lib-message"), what="the delete message")
    wait_for(lambda: sid not in br.find_element("#lib-table").text, what="the row gone")
    assert not (app_dirs["home"] / "library" / f"{sid}.json").exists()
    open_page(br, "/library?solution=squared")
    wait_for(lambda: br.find_element("#lib-download-button").text.startswith("Download the population"),
             what="the shipped solution shown")
    assert not br.find_element("#lib-edit").is_displayed()  # shipped: no rename, no delete
    assert console_errors(br) == []
    for filler in fillers:
        library.remove(filler)


def _alert(br):
    """The browser's open confirm dialog, or None."""
    from selenium.common.exceptions import NoAlertPresentException

    try:
        alert = br.driver.switch_to.alert
        _ = alert.text
        return alert
    except NoAlertPresentException:
        return None
