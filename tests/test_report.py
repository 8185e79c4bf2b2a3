"""report.html, loaded by a real headless browser (Debian's chromium): the page loads, its key table and every
figure render (images decoded with their natural size)."""

import html
import json
import re
import shutil
import subprocess

import pytest

from fwbev_ocp.study import Benchmark, Transmission

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (apt-get install -y chromium)")

#: appended to a copy of the page: after load, the images' decoded sizes and the tables' row counts
PROBE = """<script>window.addEventListener('load', () => {
  const imgs = Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth,
                                                      i.naturalHeight]);
  const tables = Array.from(document.querySelectorAll('table')).map(t => t.rows.length);
  const out = document.createElement('pre'); out.id = 'fwbev-probe';
  out.textContent = JSON.stringify({title: document.title, imgs: imgs, tables: tables,
                                    command: document.getElementById('command').textContent});
  document.body.appendChild(out);
});</script>"""


def rendered(folder, tmp_path) -> dict:
    page = (folder / "report.html").read_text()
    probe = folder / "probe.html"
    probe.write_text(page.replace("</body>", PROBE + "</body>"))
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
           "--no-first-run", "--disable-component-update", "--disable-sync", f"--user-data-dir={tmp_path / 'ud'}",
           "--virtual-time-budget=15000", "--dump-dom", probe.as_uri()]
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
    probe.unlink()
    found = re.search(r'<pre id="fwbev-probe">(.*?)</pre>', dom, re.S)
    assert found, f"the page did not finish loading: {dom[:500]}"
    return json.loads(html.unescape(found.group(1)))


@pytest.mark.parametrize("make, table_rows", [
    # Table 20: its 16 rows, energy per km and the hybrid against the BEV, plus the header row
    (lambda: Benchmark(cycles=["builtin:ece15"], soe_step_pct=0.5, start_soe_pct=20, soc_iterations=1), 19),
    (lambda: Transmission(), 9),
])
def test_report_renders_in_a_browser(make, table_rows, tmp_path):
    result = make().run()
    folder = result.save(tmp_path / result.study)
    figures = sorted(p.name for p in folder.glob("*.png"))
    page = rendered(folder, tmp_path)
    assert page["title"] == result.title
    assert page["command"].startswith(f"python -m studies.{result.study}")
    assert page["tables"] and page["tables"][0] == table_rows              # header + one row per quantity/design
    assert sorted(src for src, *_ in page["imgs"]) == figures and len(figures) >= 3
    for src, complete, width, height in page["imgs"]:
        assert complete and width > 200 and height > 150, (src, width, height)
    captions = re.findall(r"<figcaption>(.*?) \(<a href='(.*?)'>", (folder / "report.html").read_text())
    assert sorted(name for _, name in captions) == figures         # every figure says what it shows, then its file
    assert all(words and words != name for words, name in captions)
