"""The image comparison viewer: choose a scene and a method, switch between the method's
image, the reference and the error map (keys 1/2/3, or space to flip method <-> reference;
arrows step through methods and scenes), zoom to single pixels (``image-rendering:
pixelated``; keys + and -, or the mouse wheel), with the error map's colour scale beside it.

Self-contained: the images are PNG files under ``gallery/`` next to the page, referenced by
relative paths, and the index of scenes and methods is embedded in the page as JSON, so it
works from a file opened without a server or network. Images are written at full
resolution (a zoomed pixel is a rendered pixel), sRGB-encoded; the error map is the
max-channel absolute difference on a log scale (``ERROR_RANGE``), uncovered pixels grey.
"""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ERROR_RANGE = (1e-7, 1.0)  # log10 colour scale of the error maps


def srgb(rgb: np.ndarray) -> np.ndarray:
    """sRGB-encoded values (the standard transfer curve) of linear RGB, clipped to [0, 1]."""
    x = np.clip(rgb, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


def _write_png(path: Path, rgb01: np.ndarray) -> None:
    """8-bit PNG of an RGB(A) array in [0, 1] (fast zlib level: the gallery has ~700 images),
    written atomically (a temp file, then ``os.replace``: two reports sharing one folder, or
    one killed while writing, never leave half a file)."""
    from PIL import Image
    from shadebench.core.cache import atomic
    with atomic(path, keep_suffix=True) as tmp:
        Image.fromarray(np.round(np.clip(rgb01, 0, 1) * 255).astype(np.uint8)).save(tmp, compress_level=2)


def save_image(path: Path, rgb: np.ndarray) -> None:
    """sRGB PNG of a linear image; non-finite pixels (a broken method) drawn cyan, not hidden."""
    bad = ~np.isfinite(rgb).all(axis=-1)
    out = srgb(np.nan_to_num(rgb, nan=0.0, posinf=1.0, neginf=0.0))
    out[bad] = (0.0, 1.0, 1.0)
    _write_png(path, out)


def save_error(path: Path, img: np.ndarray, ref: np.ndarray, mask: np.ndarray) -> None:
    """The error map of ``img`` against ``ref`` as a PNG at ``path``: max-channel absolute difference
    on the log scale :data:`ERROR_RANGE` (inferno), pixels outside ``mask`` grey, non-finite ones cyan."""
    err = np.abs(img - ref).max(axis=-1)
    lo, hi = np.log10(ERROR_RANGE[0]), np.log10(ERROR_RANGE[1])
    with np.errstate(invalid="ignore"):
        v = (np.log10(np.maximum(err, ERROR_RANGE[0])) - lo) / (hi - lo)
    rgba = plt.get_cmap("inferno")(np.clip(np.nan_to_num(v, nan=1.0), 0, 1))
    rgba[~mask] = (0.25, 0.25, 0.25, 1.0)
    rgba[mask & ~np.isfinite(err)] = (0.0, 1.0, 1.0, 1.0)  # NaN/inf pixels: cyan, not hidden
    _write_png(path, rgba[..., :3])


def colourbar(path: Path) -> None:
    """The error map's colour scale (log, :data:`ERROR_RANGE`) as a PNG at ``path``."""
    fig, ax = plt.subplots(figsize=(4.8, 0.75))
    norm = matplotlib.colors.LogNorm(*ERROR_RANGE)
    fig.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap="inferno"), cax=ax,
                 orientation="horizontal", label="error map: max-channel |I - I_ref| (linear)")
    fig.subplots_adjust(left=0.04, right=0.96, bottom=0.6, top=0.95)
    fig.savefig(path, dpi=110)
    plt.close(fig)


VIEWER_HTML = """
<h2>Image comparison viewer</h2>
<p>Choose a scene and a method; <b>1</b> method, <b>2</b> reference, <b>3</b> error map
(or click the buttons), <b>space</b> or a click on the image flips between the method and the reference,
<b>&larr; &rarr;</b> previous / next method, <b>&uarr; &darr;</b> previous / next scene,
<b>+ / &minus;</b> or the mouse wheel zoom (to single pixels). Images: {note}.</p>
<div id="viewer">
 <div class="vbar">
  <label>scene <select id="v-scene"></select></label>
  <label>method <select id="v-method"></select></label>
  <span class="vmodes"><button data-mode="method" id="v-b-method">1 method</button><button
   data-mode="reference" id="v-b-reference">2 reference</button><button data-mode="error"
   id="v-b-error">3 error map</button></span>
  <span>zoom <button id="v-zoom-out">&minus;</button> <span id="v-zoom">1&times;</span>
   <button id="v-zoom-in">+</button> <button id="v-zoom-fit">fit</button></span>
 </div>
 <div id="v-stage"><img id="v-img" alt="comparison image"></div>
 <div class="vfoot"><span id="v-caption"></span> <span id="v-pixel"></span>
  <img id="v-scale" src="img/error-scale.png" alt="error map colour scale"></div>
</div>
<style>
#viewer{{border:1px solid #ddd;border-radius:6px;padding:8px;background:#f5f5f5}}
.vbar{{display:flex;flex-wrap:wrap;gap:14px;align-items:center;margin-bottom:6px}}
.vbar select{{font-size:13px;max-width:330px}}
.vmodes button{{margin:0 2px;padding:3px 9px}} .vmodes button.on{{background:#2f6fdf;color:#fff;border:1px solid #2f6fdf}}
#v-stage{{height:560px;overflow:auto;background:#2b2b2b;border-radius:4px;text-align:center}}
#v-img{{image-rendering:pixelated;max-width:none;display:inline-block}}
.vfoot{{display:flex;flex-wrap:wrap;gap:16px;align-items:center;font-size:13px;margin-top:4px}}
#v-scale{{height:52px}}
</style>
"""

VIEWER_JS = """
(function(){
const D = JSON.parse(document.getElementById('viewer-data').textContent);
const $ = id => document.getElementById(id);
const sceneSel = $('v-scene'), methodSel = $('v-method'), img = $('v-img'), stage = $('v-stage');
let mode = 'method', zoom = 0;  // zoom 0 = fit the stage
D.scenes.forEach(s => sceneSel.add(new Option(s.name, s.name)));
function scene(){ return D.scenes[sceneSel.selectedIndex]; }
function fillMethods(keep){
  const s = scene(); methodSel.innerHTML = '';
  s.methods.forEach(m => methodSel.add(new Option(m.name + '  (NMSE ' + m.nmse + ')', m.name)));
  const i = s.methods.findIndex(m => m.name === keep); methodSel.selectedIndex = i >= 0 ? i : 0;
}
function method(){ return scene().methods[methodSel.selectedIndex]; }
function fitZoom(){ const s = scene(); return Math.max(1, Math.floor(Math.min((stage.clientWidth-4)/s.width, (stage.clientHeight-4)/s.height))); }
function applyZoom(cx, cy){
  const s = scene(), z = zoom || fitZoom();
  const fx = (stage.scrollLeft + (cx ?? stage.clientWidth/2)) / Math.max(img.width, 1);
  const fy = (stage.scrollTop + (cy ?? stage.clientHeight/2)) / Math.max(img.height, 1);
  img.style.width = (s.width * z) + 'px'; img.style.height = (s.height * z) + 'px';
  img.width = s.width * z; img.height = s.height * z;
  stage.scrollLeft = fx * s.width * z - (cx ?? stage.clientWidth/2);
  stage.scrollTop = fy * s.height * z - (cy ?? stage.clientHeight/2);
  $('v-zoom').textContent = z + '\\u00d7' + (zoom ? '' : ' (fit)');
}
function show(){
  const s = scene(), m = method();
  const src = mode === 'reference' ? s.reference : (mode === 'error' ? m.error : m.image);
  img.src = src; img.dataset.mode = mode;
  ['method','reference','error'].forEach(k => $('v-b-' + k).classList.toggle('on', k === mode));
  $('v-caption').innerHTML = '<b>' + s.name + '</b> &middot; ' + (mode === 'reference' ? 'Mitsuba reference' :
      '<b>' + m.name + '</b> ' + (mode === 'error' ? 'error map' : 'image')) + ' &middot; NMSE ' + m.nmse;
  $('v-scale').style.visibility = mode === 'error' ? 'visible' : 'hidden';
  applyZoom();
}
function setZoom(z, cx, cy){ zoom = Math.min(64, Math.max(1, z)); applyZoom(cx, cy); }
sceneSel.onchange = () => { fillMethods(method() && method().name); show(); };
methodSel.onchange = show;
document.querySelectorAll('#viewer [data-mode]').forEach(b => b.onclick = () => { mode = b.dataset.mode; show(); });
$('v-zoom-in').onclick = () => setZoom((zoom || fitZoom()) * 2);
$('v-zoom-out').onclick = () => setZoom(Math.floor((zoom || fitZoom()) / 2));
$('v-zoom-fit').onclick = () => { zoom = 0; applyZoom(); };
stage.addEventListener('wheel', e => { e.preventDefault(); const r = stage.getBoundingClientRect();
  const z = zoom || fitZoom(); setZoom(e.deltaY < 0 ? z * 2 : Math.floor(z / 2), e.clientX - r.left, e.clientY - r.top); },
  {passive: false});
img.addEventListener('click', () => { mode = mode === 'reference' ? 'method' : 'reference'; show(); });
img.title = 'click: flip between the method and the reference';
img.addEventListener('mousemove', e => { const s = scene(), z = img.width / s.width;
  $('v-pixel').textContent = 'pixel (' + Math.floor(e.offsetX / z) + ', ' + Math.floor(e.offsetY / z) + ')'; });
function step(sel, d){ const n = sel.options.length; sel.selectedIndex = (sel.selectedIndex + d + n) % n; sel.onchange(); }
document.addEventListener('keydown', e => {
  const r = document.getElementById('viewer').getBoundingClientRect();
  if(r.bottom < 0 || r.top > window.innerHeight) return;  // only while the viewer is on screen
  if(e.target.tagName === 'INPUT') return;
  const k = e.key;
  if(k === '1' || k === 'm'){ mode = 'method'; show(); }
  else if(k === '2' || k === 'r'){ mode = 'reference'; show(); }
  else if(k === '3' || k === 'e'){ mode = 'error'; show(); }
  else if(k === ' '){ mode = mode === 'reference' ? 'method' : 'reference'; show(); }
  else if(k === '+' || k === '='){ setZoom((zoom || fitZoom()) * 2); }
  else if(k === '-' || k === '_'){ setZoom(Math.floor((zoom || fitZoom()) / 2)); }
  else if(k === 'ArrowRight'){ step(methodSel, 1); } else if(k === 'ArrowLeft'){ step(methodSel, -1); }
  else if(k === 'ArrowDown'){ step(sceneSel, 1); } else if(k === 'ArrowUp'){ step(sceneSel, -1); }
  else return;
  e.preventDefault();
});
fillMethods(); show();
window.sbViewer = {show, setZoom, get zoom(){ return zoom || fitZoom(); }, get mode(){ return mode; }};
})();
"""


def viewer_html(entries: list[dict], note: str) -> tuple[str, str]:
    """(html, js) of the viewer; ``entries``: per scene ``{name, width, height, reference,
    methods: [{name, image, error, nmse}]}`` with paths relative to the page."""
    data = json.dumps({"scenes": entries}).replace("</", "<\\/")
    return (VIEWER_HTML.format(note=note)
            + f"<script type='application/json' id='viewer-data'>{data}</script>", VIEWER_JS)
