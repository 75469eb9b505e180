"""Plain-HTML building blocks shared by the run report and the batch / sweep report.

page() wraps a body in a self-contained page (inline CSS, no network). Its inline
script marks every <img> and <video> with data-loaded="1" once it loaded or "0" when it
failed, counts script errors, and sets <body data-report-check="done"> when all media
settled: the browser test (tests/report/check_page.py) reads those marks from the DOM.
"""
import html
import os
import shutil
import tempfile

STYLE = """
body { font-family: sans-serif; margin: 1.5em; max-width: 1250px; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 3px 8px; text-align: left; }
th { background: #eee; }
td.num { text-align: right; font-family: monospace; }
.pass { color: #080; font-weight: bold; } .fail { color: #c00; font-weight: bold; }
figure { margin: 1em 0 2em; } figcaption { color: #555; font-size: 0.9em; }
img.plot { max-width: 100%; border: 1px solid #ddd; }
div.videos { display: flex; flex-wrap: wrap; gap: 1em; } figure.video { width: 600px; margin: 0 0 1em; }
figure.video video { width: 100%; }
img.layer { width: 300px; border: 1px solid #ddd; margin-right: 8px; }
#report-media-errors { color: #c00; font-weight: bold; }
"""

# marks media as they settle; written so that it needs nothing but the DOM
CHECK_SCRIPT = """
(function () {
  var errors = 0;
  window.addEventListener('error', function (e) {
    if (e.target === window || !e.target.tagName) { errors += 1; document.body.dataset.scriptErrors = errors; }
  }, true);
  function settle() {
    var media = Array.prototype.slice.call(document.querySelectorAll('img, video'));
    var pending = media.length;
    var failed = [];
    function done(el, ok) {
      if (el.dataset.loaded) return;
      el.dataset.loaded = ok ? '1' : '0';
      if (!ok) failed.push(el.getAttribute('src') || (el.querySelector('source') || {}).src);
      pending -= 1;
      if (pending === 0) finish();
    }
    function finish() {
      if (failed.length) {
        document.getElementById('report-media-errors').textContent =
            failed.length + ' file(s) did not load: ' + failed.join(', ');
      }
      document.body.dataset.scriptErrors = errors;
      document.body.dataset.reportCheck = 'done';
    }
    if (pending === 0) { finish(); return; }
    media.forEach(function (el) {
      if (el.tagName === 'IMG') {
        if (el.complete) { done(el, el.naturalWidth > 0); return; }
        el.addEventListener('load', function () { done(el, el.naturalWidth > 0); });
        el.addEventListener('error', function () { done(el, false); });
      } else {
        if (el.readyState >= 2) { done(el, el.videoWidth > 0); return; }
        el.addEventListener('loadeddata', function () { done(el, el.videoWidth > 0); });
        el.addEventListener('error', function () { done(el, false); }, true);
        var source = el.querySelector('source');
        if (source) source.addEventListener('error', function () { done(el, false); });
      }
    });
  }
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', settle); else settle();
})();
"""


def esc(text):
    return html.escape(str(text), quote=True)


def page(title, body):
    """A complete HTML document with the media check script."""
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{esc(title)}</title>"
            f"<style>{STYLE}</style></head>\n<body>\n<h1>{esc(title)}</h1>\n"
            f"<p id=\"report-media-errors\"></p>\n{body}\n<script>{CHECK_SCRIPT}</script>\n</body></html>\n")


def table(header, rows, numeric=()):
    """An HTML table; cells are already-escaped HTML; columns whose index is in `numeric` align right."""
    head = "".join(f"<th>{esc(h)}</th>" for h in header)
    lines = []
    for row in rows:
        cells = "".join(f"<td class=\"num\">{c}</td>" if i in numeric else f"<td>{c}</td>" for i, c in enumerate(row))
        lines.append(f"<tr>{cells}</tr>")
    return f"<table><tr>{head}</tr>\n" + "\n".join(lines) + "</table>\n"


def verdict(passed):
    return "<span class=\"pass\">PASS</span>" if passed else "<span class=\"fail\">FAIL</span>"


def number(value, digits=4):
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (int, float)):
        return f"{value:.{digits}g}"
    return esc(value) if value is not None else "-"


def write_atomically(path, text):
    """Writes `text` to a temporary file beside `path` and renames it over `path`."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, temp = tempfile.mkstemp(prefix=".report-", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(temp, 0o644)
        os.replace(temp, path)
    except BaseException:
        if os.path.exists(temp):
            os.unlink(temp)
        raise


def bullet_list(title, items):
    """An <h2> heading (`title` is HTML) over a bullet list of escaped `items`."""
    return f"<h2>{title}</h2><ul>" + "".join(f"<li>{esc(i)}</li>" for i in items) + "</ul>"


def publish_folder(staging, final):
    """Moves the finished `staging` folder to `final`, replacing an older one there."""
    if os.path.isdir(final):
        shutil.rmtree(final)
    os.chmod(staging, 0o755)
    os.rename(staging, final)
