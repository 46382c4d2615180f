"""The HTML page around the report's sections: a navigation column (one entry per section),
readable tables (every table scrolls inside its section instead of widening the page, and
sorts by any column on a click of its header), and nothing fetched from the network: the
page opens from disk (``file://``) with no server.
"""
from __future__ import annotations

import html
import re

STYLE = """
*{box-sizing:border-box}
body{font:14px/1.45 system-ui,-apple-system,'Segoe UI',sans-serif;margin:0;color:#1d1d1f;background:#fafafa}
nav{position:fixed;top:0;left:0;bottom:0;width:210px;overflow-y:auto;background:#20252b;color:#ddd;
 padding:14px 10px;font-size:13px}
nav a{color:#cfe3ff;text-decoration:none;display:block;padding:3px 6px;border-radius:4px}
nav a:hover,nav a.here{background:#37404a;color:#fff}
nav .title{font-weight:600;color:#fff;font-size:15px;margin:0 6px 10px}
main{margin-left:210px;padding:10px 28px 60px;max-width:1190px}
section{background:#fff;border:1px solid #e3e3e3;border-radius:6px;padding:4px 20px 14px;margin:16px 0}
h1{font-size:24px;margin:14px 0 4px}h2{font-size:20px;border-bottom:1px solid #eee;padding-bottom:4px}
h3{font-size:16px;margin-top:22px}
img{max-width:100%;height:auto}
.tw{overflow-x:auto;max-width:100%;margin:6px 0 12px}
table{border-collapse:collapse;font-size:12.5px}
table td,table th{padding:2px 7px;border-bottom:1px solid #e6e6e6;text-align:right;white-space:nowrap}
table thead th{position:sticky;top:0;background:#f0f2f5;text-align:center;cursor:pointer;user-select:none}
table thead th.asc::after{content:' \\25B2';font-size:9px}table thead th.desc::after{content:' \\25BC';font-size:9px}
table tbody th{text-align:left;font-weight:600}
table td.txt{text-align:left;white-space:normal;max-width:420px}
table td.na{color:#999}table td.bad{background:#d9d9d9;color:#000;font-weight:600}
table small{color:#666}
caption{caption-side:bottom;text-align:left;font-size:12px;color:#555;padding-top:3px}
.row{display:flex;flex-wrap:wrap;gap:8px}figure{margin:0}
.claims{list-style:none;padding:0;margin:0}
.claims li{border-bottom:1px solid #eee;padding:4px 0}
.claims summary{cursor:pointer}
.claims .body{padding:4px 10px 8px 28px;font-size:13px;color:#333}
.claims .body dt{font-weight:600}.claims .body dd{margin:0 0 4px 12px}
.claims .body ul{margin:0;padding-left:18px}.claims .body li{border:0;padding:0}
.v{display:inline-block;min-width:98px;text-align:center;border-radius:10px;padding:0 8px;font-size:12px;
 font-weight:600;margin-right:6px}
.v.holds{background:#cdeccd;color:#155d15}.v.fails{background:#f6cccc;color:#8a1111}
.v.depends{background:#f8e6b5;color:#6b4e00}.v.short{background:#f9d9bf;color:#7a3a00}
.v.undecided{background:#dde3ee;color:#2a3d5e}
.cid{font-family:ui-monospace,monospace;font-weight:600;margin-right:6px}
.legend{font-size:12px;color:#444}.swatch{display:inline-block;width:34px;height:11px;vertical-align:middle}
details.about{font-size:12.5px;color:#444}
details.fold{margin:6px 0}details.fold>summary{cursor:pointer;font-weight:600;font-size:15px;padding:3px 0}
"""

SORT_JS = """
function sbSortable(table){
  const head = table.tHead; if(!head) return;
  const row = head.rows[head.rows.length-1];
  Array.from(row.cells).forEach((th, col) => {
    th.title = 'click to sort';
    th.addEventListener('click', () => {
      const body = table.tBodies[0]; if(!body) return;
      const asc = !th.classList.contains('asc');
      Array.from(row.cells).forEach(c => c.classList.remove('asc','desc'));
      th.classList.add(asc ? 'asc' : 'desc');
      const key = tr => { const c = tr.cells[col]; if(!c) return ''; 
        const raw = c.dataset.v !== undefined ? c.dataset.v : c.textContent.trim();
        const x = parseFloat(raw.replace(/[,\\u2009 ]/g,'')); return isNaN(x) ? raw : x; };
      const rows = Array.from(body.rows);
      rows.sort((a,b) => { const x = key(a), y = key(b);
        if(x === '' && y !== '') return 1; if(y === '' && x !== '') return -1;
        if(typeof x === 'number' && typeof y === 'number') return asc ? x-y : y-x;
        return asc ? String(x).localeCompare(String(y)) : String(y).localeCompare(String(x)); });
      rows.forEach(r => body.appendChild(r));
    });
  });
}
document.querySelectorAll('main table').forEach(sbSortable);
const sbLinks = Array.from(document.querySelectorAll('nav a'));
const sbObserver = new IntersectionObserver(es => es.forEach(e => { if(e.isIntersecting){
  sbLinks.forEach(a => a.classList.toggle('here', a.getAttribute('href') === '#' + e.target.id)); } }),
  {rootMargin: '0px 0px -70% 0px'});
document.querySelectorAll('main section').forEach(s => sbObserver.observe(s));
"""


def wrap_tables(fragment: str) -> str:
    """Put every table of a section's HTML in a scrolling box (a wide table then scrolls
    inside its section, and the page keeps the window's width)."""
    out = re.sub(r"<table\b", "<div class='tw'><table", fragment)
    return re.sub(r"</table>", "</table></div>", out)


def fold(title: str, content: str) -> str:
    """A table one click away: a closed <details> with the title as its summary."""
    return (f"<details class='fold'><summary>{html.escape(title)}</summary>{content}</details>")


def first_heading(fragments: list[str], fallback: str) -> str:
    """The text of the first <h2> of a section (its navigation label)."""
    m = re.search(r"<h2[^>]*>(.*?)</h2>", "".join(fragments), re.S)
    return re.sub(r"<[^>]+>", "", m.group(1)).strip() if m else fallback


def page(title: str, sections: list[tuple[str, str, str]], scripts: list[str] = ()) -> str:
    """The whole document: ``sections`` are (id, navigation label, html)."""
    nav = "".join(f"<a href='#{sid}'>{html.escape(label)}</a>" for sid, label, _ in sections)
    body = "\n".join(f"<section id='{sid}'>\n{content}\n</section>" for sid, _, content in sections)
    js = "\n".join([SORT_JS, *scripts])
    return (f"<!doctype html><html lang='en'><head><meta charset='utf-8'>"
            f"<meta name='viewport' content='width=device-width,initial-scale=1'>"
            f"<title>{html.escape(title)}</title><style>{STYLE}</style></head><body>"
            f"<nav><div class='title'>{html.escape(title)}</div>{nav}</nav>"
            f"<main>\n{body}\n</main><script>{js}</script></body></html>")
