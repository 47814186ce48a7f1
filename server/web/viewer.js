// The mcvr web viewer. The view (volume, mode, azimuth, elevation, size,
// samples, and how the volume's values become densities: density and
// window) comes from the page's query string and the controls. While the
// image is dragged it shows quick low-sample renders (/render with
// `preview` samples, one request at a time); once released it reads the
// progressive stream (/render/stream), a multipart/x-mixed-replace
// response, part by part, so that it can show each frame's X-Samples and
// X-Estimated-RMSE as the image refines. A new view aborts the stream in
// progress, which cancels the server's work for it.
//
// A shift-drag (or a right-button drag) sets a window instead of turning
// the view: a new window is a new cloud on the server, so it is asked for
// once, when the drag ends, not while it moves.
//
// A volume the server guards with a bearer token (serve --tokens) is shown
// once the token is entered in the page's token field: every request then
// carries it as "Authorization: Bearer". It is kept for the tab only
// (sessionStorage), never put in the address, and a 401 answer (or a 404
// to a token) shows the field with the server's message.
//
// The image element's data-state says where it is: "loading", "preview",
// "refining", "done" (the last frame of the stream is shown) or "error";
// data-azimuth, data-elevation, data-samples and data-density (the density
// parameters it was drawn with) describe the image shown.
'use strict';

const DEGREES_PER_PIXEL = 0.5;
const PREVIEW_SAMPLES = 65536;
// A window drag across the whole image changes the width by this factor
// of itself, and the level by the width.
const WINDOW_DRAG_PER_IMAGE = 2;
// The window a drag starts from when none is chosen, by the volume's type.
const TYPE_WINDOWS = {
  uint8: [0, 255], int8: [-128, 127], uint16: [0, 4095], int16: [-1000, 2000],
  uint32: [0, 65535], int32: [-1000, 2000], float: [0, 1], double: [0, 1],
};

const query = new URLSearchParams(location.search);
const view = {
  volume: query.get('volume') || '',
  mode: query.get('mode') || 'xray',
  azimuth: Number(query.get('azimuth') || 30),
  elevation: Number(query.get('elevation') || 20),
  size: Number(query.get('size') || 512),
  samples: query.get('samples') || 'auto',
  // "values", "hu", a window preset's name or "window" (view.window); ''
  // until init() chooses by the volume's type.
  density: query.get('density') || '',
  window: parseWindow(query.get('window')),
};
let presets = [];  // the server's window presets: {name, low, high}
let volumes = [];  // the server's volumes

function parseWindow(text) {
  const parts = (text || '').split(',').map(Number);
  return parts.length === 2 && parts.every(Number.isFinite) && parts[0] < parts[1]
    ? { low: parts[0], high: parts[1] } : null;
}

const img = document.getElementById('view');
const volumeSelect = document.getElementById('volume');
const modeSelect = document.getElementById('mode');
const densitySelect = document.getElementById('density');
const text = {
  angles: document.getElementById('angles'),
  samples: document.getElementById('samples'),
  error: document.getElementById('error'),
  status: document.getElementById('status'),
  window: document.getElementById('window'),
};

const tokenLabel = document.getElementById('sign-in');
const tokenInput = document.getElementById('token');
const TOKEN_KEY = 'mcvr-token';

// fetch() with the viewer's token, when it has one.
function api(url, options = {}) {
  const token = sessionStorage.getItem(TOKEN_KEY);
  if (!token) return fetch(url, options);
  return fetch(url, { ...options, headers: { ...options.headers, Authorization: `Bearer ${token}` } });
}

// A refusal for want of the right token: the field, and why.
function askForToken(message) {
  tokenLabel.hidden = false;
  tokenInput.focus();
  const had = sessionStorage.getItem(TOKEN_KEY) ? 'the token entered' : 'no token';
  setState('error', `${message} (${had}; enter the volume's token)`);
}

let stream = null;     // the AbortController of the stream being read
let retryTimer = null; // a stream waiting for the server's cloud
let previewBusy = false;
let previewAgain = false;

// The density parameters of the view, as the server's queries take them.
function densityParams() {
  if (view.density === 'hu') return { density: 'hu' };
  if (view.density === 'window' && view.window)
    return { window: `${view.window.low},${view.window.high}` };
  if (presets.some((p) => p.name === view.density)) return { window: view.density };
  return {};
}

function imageQuery(samples) {
  const p = new URLSearchParams({
    width: view.size, height: view.size,
    azimuth: view.azimuth.toFixed(2), elevation: view.elevation.toFixed(2),
    mode: view.mode, samples: String(samples), format: 'png', ...densityParams(),
  });
  return `/api/v1/volumes/${encodeURIComponent(view.volume)}/render?${p}`;
}

function setState(state, message = '') {
  img.dataset.state = state;
  text.status.textContent = message;
}

function showAngles() {
  text.angles.textContent =
    `azimuth ${view.azimuth.toFixed(1)}°, elevation ${view.elevation.toFixed(1)}°`;
}

// Shows one encoded image; resolves once the element has decoded it, so
// that whoever reads data-state sees the pixels it describes.
async function showImage(blob, samples, rmse, angles) {
  const url = URL.createObjectURL(blob);
  const old = img.src;
  img.src = url;
  try {
    await img.decode();
  } catch (e) {
    // A newer image replaced this one before it decoded: nothing to show.
  }
  if (old.startsWith('blob:')) URL.revokeObjectURL(old);
  img.dataset.azimuth = angles.azimuth;
  img.dataset.elevation = angles.elevation;
  img.dataset.samples = samples;
  img.dataset.density = angles.density;
  text.samples.textContent = `${Number(samples).toLocaleString('en')} samples`;
  text.error.textContent = `est. error ${Number(rmse).toFixed(2)} gray levels`;
}

function updateAddress() {
  const p = new URLSearchParams({
    volume: view.volume, mode: view.mode, azimuth: view.azimuth.toFixed(2),
    elevation: view.elevation.toFixed(2), size: view.size, samples: view.samples,
    density: view.density,
  });
  if (view.density === 'window' && view.window) p.set('window', `${view.window.low},${view.window.high}`);
  history.replaceState(null, '', `?${p}`);
}

// What the image shown is of: its angles and its density parameters.
function currentAngles() {
  return {
    azimuth: view.azimuth.toFixed(2), elevation: view.elevation.toFixed(2),
    density: new URLSearchParams(densityParams()).toString(),
  };
}

// The window the view uses now, or the one a drag starts from.
function currentWindow() {
  if (view.density === 'window' && view.window) return view.window;
  const preset = presets.find((p) => p.name === view.density);
  if (preset) return { low: preset.low, high: preset.high };
  const volume = volumes.find((v) => v.name === view.volume);
  const [low, high] = TYPE_WINDOWS[volume ? volume.type : ''] || [0, 1];
  return { low, high };
}

function showWindow() {
  const w = densityParams().window ? currentWindow() : null;
  text.window.textContent = w
    ? `· window ${w.low}..${w.high} (level ${(w.low + w.high) / 2}, width ${w.high - w.low})` : '';
}

function stopStream() {
  if (stream) stream.abort();
  stream = null;
  clearTimeout(retryTimer);
}

function indexOf(bytes, pattern, from) {
  outer: for (let i = from; i + pattern.length <= bytes.length; ++i) {
    for (let j = 0; j < pattern.length; ++j) if (bytes[i + j] !== pattern[j]) continue outer;
    return i;
  }
  return -1;
}

// Reads a multipart/x-mixed-replace body part by part: each part is its
// header fields, a blank line, Content-Length bytes, then the delimiter.
async function readParts(response, boundary, onPart) {
  const encoder = new TextEncoder();
  const blank = encoder.encode('\r\n\r\n');
  const delimiter = encoder.encode(`\r\n--${boundary}`);
  const reader = response.body.getReader();
  let bytes = new Uint8Array(0);
  let at;
  let started = false;
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    const joined = new Uint8Array(bytes.length + value.length);
    joined.set(bytes);
    joined.set(value, bytes.length);
    bytes = joined;
    if (!started) {
      const open = encoder.encode(`--${boundary}\r\n`);
      if (bytes.length < open.length) continue;
      bytes = bytes.slice(open.length);
      started = true;
    }
    for (;;) {
      at = indexOf(bytes, blank, 0);
      if (at < 0) break;
      const fields = new TextDecoder().decode(bytes.slice(0, at)).split('\r\n');
      const headers = {};
      for (const line of fields) {
        const colon = line.indexOf(':');
        if (colon > 0) headers[line.slice(0, colon).trim().toLowerCase()] = line.slice(colon + 1).trim();
      }
      const length = Number(headers['content-length']);
      const end = at + 4 + length;
      // The part, its delimiter and the two bytes after it ("\r\n" or "--").
      if (bytes.length < end + delimiter.length + 2) break;
      const body = bytes.slice(at + 4, end);
      const last = bytes[end + delimiter.length] === 45;  // '-': the closing delimiter
      await onPart(headers, body, last);
      if (last) return;
      bytes = bytes.slice(end + delimiter.length + 2);
    }
  }
}

async function startStream() {
  stopStream();
  if (!view.volume) return;
  updateAddress();
  const controller = new AbortController();
  stream = controller;
  const angles = currentAngles();
  showWindow();
  const url = imageQuery(view.samples).replace('/render?', '/render/stream?');
  setState('refining');
  try {
    const response = await api(url, { signal: controller.signal });
    if (!response.ok) {
      const problem = await response.json().catch(() => ({ error: { message: response.statusText } }));
      // A guarded volume is answered as an absent one: 401 without a token,
      // 404 to a token that does not open it.
      if (response.status === 401 || (response.status === 404 && sessionStorage.getItem(TOKEN_KEY))) {
        askForToken(problem.error.message);
        return;
      }
      const retry = Number(response.headers.get('Retry-After') || 0);
      if (response.status === 503 && retry > 0) {
        setState('loading', `${problem.error.message}`);
        retryTimer = setTimeout(startStream, retry * 1000);
        return;
      }
      setState('error', problem.error.message);
      return;
    }
    const type = response.headers.get('Content-Type') || '';
    const boundary = (type.match(/boundary=([^;]+)/) || [])[1];
    await readParts(response, boundary, async (headers, body, last) => {
      if (stream !== controller) return;
      await showImage(new Blob([body], { type: headers['content-type'] }),
                      headers['x-samples'], headers['x-estimated-rmse'], angles);
      if (last && stream === controller) setState('done');
    });
  } catch (e) {
    if (e.name !== 'AbortError') setState('error', String(e));
  }
}

async function preview() {
  if (previewBusy) {
    previewAgain = true;
    return;
  }
  previewBusy = true;
  const angles = currentAngles();
  try {
    const response = await api(imageQuery(PREVIEW_SAMPLES));
    if (response.ok && !stream) {
      await showImage(await response.blob(), response.headers.get('X-Samples'),
                      response.headers.get('X-Estimated-RMSE'), angles);
      if (!stream) setState('preview');
    }
  } catch (e) {
    setState('error', String(e));
  }
  previewBusy = false;
  if (previewAgain) {
    previewAgain = false;
    preview();
  }
}

let drag = null;
img.addEventListener('pointerdown', (e) => {
  stopStream();
  drag = { x: e.clientX, y: e.clientY, azimuth: view.azimuth, elevation: view.elevation };
  if (e.shiftKey || e.button === 2) drag.window = currentWindow();
  img.setPointerCapture(e.pointerId);
  e.preventDefault();
});
img.addEventListener('contextmenu', (e) => e.preventDefault());

// Across: the width grows or shrinks by a factor; down: the level rises by
// the width. Whole numbers: every window is a cloud the server keeps.
function draggedWindow(start, dx, dy) {
  const width0 = start.high - start.low;
  const width = Math.max(1e-6, width0 * Math.pow(WINDOW_DRAG_PER_IMAGE, dx / view.size));
  const level = (start.low + start.high) / 2 + width0 * dy / view.size;
  const round = width0 >= 10 ? Math.round : (v) => Number(v.toPrecision(3));
  const low = round(level - width / 2);
  return { low, high: Math.max(round(level + width / 2), low + (width0 >= 10 ? 1 : 1e-3)) };
}

img.addEventListener('pointermove', (e) => {
  if (!drag) return;
  if (drag.window) {
    view.window = draggedWindow(drag.window, e.clientX - drag.x, e.clientY - drag.y);
    view.density = 'window';
    densitySelect.value = 'window';
    showWindow();
    return;
  }
  view.azimuth = drag.azimuth + DEGREES_PER_PIXEL * (e.clientX - drag.x);
  view.elevation = Math.max(-90, Math.min(90, drag.elevation + DEGREES_PER_PIXEL * (e.clientY - drag.y)));
  showAngles();
  preview();
});
const release = () => {
  if (!drag) return;
  drag = null;
  startStream();
};
img.addEventListener('pointerup', release);
img.addEventListener('pointercancel', release);

modeSelect.addEventListener('change', () => {
  view.mode = modeSelect.value;
  startStream();
});
volumeSelect.addEventListener('change', () => {
  view.volume = volumeSelect.value;
  startStream();
});
densitySelect.addEventListener('change', () => {
  view.density = densitySelect.value;
  if (view.density === 'window' && !view.window) view.window = currentWindow();
  startStream();
});

// The volumes the server shows this viewer (guarded ones with their token).
async function listVolumes() {
  const list = await (await api('/api/v1/volumes')).json();
  volumes = list.volumes;
  presets = list.windowPresets || [];
  volumeSelect.replaceChildren();
  for (const v of list.volumes) {
    const option = document.createElement('option');
    option.value = v.name;
    option.textContent = `${v.name} (${v.dims.join('×')})`;
    volumeSelect.append(option);
  }
}

tokenInput.addEventListener('change', async () => {
  if (tokenInput.value) sessionStorage.setItem(TOKEN_KEY, tokenInput.value);
  else sessionStorage.removeItem(TOKEN_KEY);
  await listVolumes();
  if (volumes.some((v) => v.name === view.volume)) volumeSelect.value = view.volume;
  startStream();
});

async function init() {
  img.width = view.size;
  img.height = view.size;
  modeSelect.value = view.mode;
  showAngles();
  tokenLabel.hidden = !sessionStorage.getItem(TOKEN_KEY);
  await listVolumes();
  if (!view.volume && volumes.length) view.volume = volumes[0].name;
  // A volume named in the address that the list does not show may be guarded:
  // its stream's answer says so.
  if (!volumes.some((v) => v.name === view.volume) && view.volume) {
    const option = document.createElement('option');
    option.value = option.textContent = view.volume;
    volumeSelect.append(option);
  }
  volumeSelect.value = view.volume;
  if (!view.volume) {
    tokenLabel.hidden = false;
    const asked = sessionStorage.getItem(TOKEN_KEY) ? 'to this token' : 'without a token';
    return setState('error', `the server offers no volume ${asked}`);
  }
  // Signed 16-bit volumes are CTs in Hounsfield units until told otherwise.
  if (!view.density) {
    const volume = volumes.find((v) => v.name === view.volume);
    view.density = volume && volume.type === 'int16' ? 'hu' : 'values';
  }
  if (view.density === 'window' && !view.window) view.density = 'values';
  densitySelect.value = view.density;
  startStream();
}

init();
