// The mcvr web viewer. The view (volume, mode, azimuth, elevation, size,
// samples) comes from the page's query string and the controls. While the
// image is dragged it shows quick low-sample renders (/render with
// `preview` samples, one request at a time); once released it reads the
// progressive stream (/render/stream), a multipart/x-mixed-replace
// response, part by part, so that it can show each frame's X-Samples and
// X-Estimated-RMSE as the image refines. A new view aborts the stream in
// progress, which cancels the server's work for it.
//
// The image element's data-state says where it is: "loading", "preview",
// "refining", "done" (the last frame of the stream is shown) or "error";
// data-azimuth, data-elevation and data-samples describe the image shown.
'use strict';

const DEGREES_PER_PIXEL = 0.5;
const PREVIEW_SAMPLES = 65536;

const query = new URLSearchParams(location.search);
const view = {
  volume: query.get('volume') || '',
  mode: query.get('mode') || 'xray',
  azimuth: Number(query.get('azimuth') || 30),
  elevation: Number(query.get('elevation') || 20),
  size: Number(query.get('size') || 512),
  samples: query.get('samples') || 'auto',
};

const img = document.getElementById('view');
const volumeSelect = document.getElementById('volume');
const modeSelect = document.getElementById('mode');
const text = {
  angles: document.getElementById('angles'),
  samples: document.getElementById('samples'),
  error: document.getElementById('error'),
  status: document.getElementById('status'),
};

let stream = null;     // the AbortController of the stream being read
let retryTimer = null; // a stream waiting for the server's cloud
let previewBusy = false;
let previewAgain = false;

function imageQuery(samples) {
  const p = new URLSearchParams({
    width: view.size, height: view.size,
    azimuth: view.azimuth.toFixed(2), elevation: view.elevation.toFixed(2),
    mode: view.mode, samples: String(samples), format: 'png',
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
  text.samples.textContent = `${Number(samples).toLocaleString('en')} samples`;
  text.error.textContent = `est. error ${Number(rmse).toFixed(2)} gray levels`;
}

function updateAddress() {
  const p = new URLSearchParams({
    volume: view.volume, mode: view.mode, azimuth: view.azimuth.toFixed(2),
    elevation: view.elevation.toFixed(2), size: view.size, samples: view.samples,
  });
  history.replaceState(null, '', `?${p}`);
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
  const angles = { azimuth: view.azimuth.toFixed(2), elevation: view.elevation.toFixed(2) };
  const url = imageQuery(view.samples).replace('/render?', '/render/stream?');
  setState('refining');
  try {
    const response = await fetch(url, { signal: controller.signal });
    if (!response.ok) {
      const problem = await response.json().catch(() => ({ error: { message: response.statusText } }));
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
  const angles = { azimuth: view.azimuth.toFixed(2), elevation: view.elevation.toFixed(2) };
  try {
    const response = await fetch(imageQuery(PREVIEW_SAMPLES));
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
  img.setPointerCapture(e.pointerId);
  e.preventDefault();
});
img.addEventListener('pointermove', (e) => {
  if (!drag) return;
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

async function init() {
  img.width = view.size;
  img.height = view.size;
  modeSelect.value = view.mode;
  showAngles();
  const list = await (await fetch('/api/v1/volumes')).json();
  for (const v of list.volumes) {
    const option = document.createElement('option');
    option.value = v.name;
    option.textContent = `${v.name} (${v.dims.join('×')})`;
    volumeSelect.append(option);
  }
  if (!view.volume && list.volumes.length) view.volume = list.volumes[0].name;
  volumeSelect.value = view.volume;
  if (!view.volume) return setState('error', 'the server offers no volume');
  startStream();
}

init();
