// The teaching page of `oe3d serve` (docs/serve.md): plain JavaScript, no build step. Every
// name shown comes from the server and is put into the page as text, never as HTML.
'use strict';

const state = {
  scene: null,        // the scene JSON of /api/scenes/NAME (objects with their answers)
  image: null,        // its picture (an Image)
  owner: null,        // Int16Array: object index per image pixel, -1 none
  selected: -1,       // the object clicked
  categories: [],
  three: null,        // the 3D view
  busy: false,
};

const COLOURS = [
  [230, 25, 75], [60, 180, 75], [0, 130, 200], [245, 130, 48], [145, 30, 180], [70, 240, 240],
  [240, 50, 230], [210, 245, 60], [250, 190, 212], [0, 128, 128], [220, 190, 255], [170, 110, 40],
];
const GREY = [150, 150, 150];

function colourOf(object) {
  return object.unknown ? GREY : COLOURS[object.index % COLOURS.length];
}

function css(rgb) { return `rgb(${rgb[0]},${rgb[1]},${rgb[2]})`; }

function $(id) { return document.getElementById(id); }

function message(text, kind) {
  const m = $('message');
  m.textContent = text;
  m.className = kind || '';
}

async function api(path, options) {
  const response = await fetch(path, options);
  let body = null;
  const type = response.headers.get('Content-Type') || '';
  if (type.startsWith('application/json')) body = await response.json();
  if (!response.ok) {
    const reason = body && body.error ? body.error : `HTTP ${response.status}`;
    const error = new Error(reason);
    error.status = response.status;
    throw error;
  }
  return body;
}

function post(path, json) {
  return api(path, {
    method: 'POST',
    headers: {'Content-Type': 'application/json'},
    body: JSON.stringify(json),
  });
}

// ---- status, scenes, categories ----

async function loadStatus() {
  const s = await api('/api/status');
  $('status').textContent =
      `memory ${s.memory} (${s.exists ? s.method : 'new, ' + s.method}), ` +
      `${s.categories} categories, ${s.instances} instances` +
      (s.unknown_threshold > 0 ? `, unknown above ${s.unknown_threshold}` : '') +
      `, segmenter ${s.segmenter}`;
}

async function loadScenes() {
  const {scenes} = await api('/api/scenes');
  const list = $('scene-list');
  list.replaceChildren();
  for (const s of scenes) {
    const li = document.createElement('li');
    const button = document.createElement('button');
    button.textContent = s.name;
    button.dataset.scene = s.name;
    if (s.source === 'upload') {
      const tag = document.createElement('span');
      tag.className = 'upload-tag';
      tag.textContent = ' (uploaded)';
      button.append(tag);
    }
    if (state.scene && state.scene.name === s.name) button.classList.add('current');
    button.addEventListener('click', () => openScene(s.name));
    li.append(button);
    list.append(li);
  }
}

function showCategories(categories) {
  state.categories = categories;
  const body = $('category-table').querySelector('tbody');
  body.replaceChildren();
  const options = $('category-options');
  options.replaceChildren();
  for (const c of categories) {
    const tr = document.createElement('tr');
    tr.dataset.category = c.name;
    const name = document.createElement('td');
    name.textContent = c.name;
    const count = document.createElement('td');
    count.className = 'count';
    count.textContent = c.instances;
    const actions = document.createElement('td');
    const rename = document.createElement('button');
    rename.textContent = 'rename';
    rename.className = 'rename';
    rename.addEventListener('click', () => renameCategory(c.name));
    const forget = document.createElement('button');
    forget.textContent = 'forget';
    forget.className = 'forget';
    forget.addEventListener('click', () => forgetCategory(c.name));
    actions.append(rename, ' ', forget);
    tr.append(name, count, actions);
    body.append(tr);
    const option = document.createElement('option');
    option.value = c.name;
    options.append(option);
  }
  $('no-categories').hidden = categories.length > 0;
}

async function loadCategories() {
  const {categories} = await api('/api/categories');
  showCategories(categories);
}

async function afterChange(result) {
  if (result.categories) showCategories(result.categories);
  await loadStatus();
  if (state.scene) {
    // Every object's answer of the scene on screen, recomputed with the new memory.
    if (result.scene && result.scene.name === state.scene.name) {
      showAnswers(result.scene);
    } else {
      showAnswers(await api(`/api/scenes/${encodeURIComponent(state.scene.name)}`));
    }
  }
}

async function forgetCategory(name) {
  if (!window.confirm(`Forget the category "${name}" and all its instances?`)) return;
  try {
    const result = await post('/api/forget', {category: name});
    await afterChange(result);
    message(`Forgot ${name}.`, 'ok');
  } catch (error) {
    message(error.message, 'error');
  }
}

async function renameCategory(name) {
  const to = window.prompt(`Rename "${name}" to:`, name);
  if (to === null || to === name) return;
  try {
    const result = await post('/api/rename', {from: name, to: to.trim()});
    await afterChange(result);
    message(`Renamed ${name} to ${to.trim()}.`, 'ok');
  } catch (error) {
    message(error.message, 'error');
  }
}

// ---- a scene ----

async function openScene(name) {
  message(`Segmenting ${name}...`);
  try {
    const scene = await api(`/api/scenes/${encodeURIComponent(name)}`);
    const image = new Image();
    image.src = scene.image.url;
    await image.decode();
    state.image = image;
    state.selected = -1;
    $('object-panel').hidden = true;
    buildOwner(scene);
    showAnswers(scene);
    for (const b of $('scene-list').querySelectorAll('button')) {
      b.classList.toggle('current', b.dataset.scene === name);
    }
    message(`${scene.objects.length} objects (segmentation ${scene.timing_ms.segmentation.toFixed(0)} ms, ` +
            `features ${scene.timing_ms.features.toFixed(0)} ms, recognition ` +
            `${scene.timing_ms.recognition.toFixed(0)} ms).`, 'ok');
    loadPoints(scene);
  } catch (error) {
    message(error.message, 'error');
  }
}

function buildOwner(scene) {
  const w = scene.image.width, h = scene.image.height;
  const owner = new Int16Array(w * h).fill(-1);
  for (const object of scene.objects) {
    for (const [row, c0, c1] of object.mask) {
      owner.fill(object.index, row * w + c0, row * w + c1 + 1);
    }
  }
  state.owner = owner;
}

function answerText(object) {
  if (object.unknown) {
    return object.distance === null ? 'Unknown' : `Unknown (nearest ${object.ranking[0].category} ${object.distance.toFixed(3)})`;
  }
  return `${object.category} ${object.distance.toFixed(3)}`;
}

function showAnswers(scene) {
  state.scene = scene;
  $('scene-title').textContent =
      `${scene.name}: ${scene.objects.length} objects, ${scene.points} points` +
      (scene.image.view === 'top' ? ' (seen from above the table)' : '');
  $('scene-title').dataset.scene = scene.name;
  drawImage();
  const list = $('object-list');
  list.replaceChildren();
  for (const object of scene.objects) {
    const li = document.createElement('li');
    li.dataset.object = object.index;
    li.dataset.category = object.category;
    const swatch = document.createElement('span');
    swatch.className = 'swatch';
    swatch.style.background = css(colourOf(object));
    li.append(swatch, `${object.index}: ${answerText(object)}`);
    li.addEventListener('click', () => select(object.index));
    list.append(li);
  }
  if (state.selected >= 0) select(state.selected);
  colourPoints();
}

function drawImage() {
  const scene = state.scene;
  const canvas = $('image-canvas');
  const w = scene.image.width, h = scene.image.height;
  canvas.width = w;
  canvas.height = h;
  const ctx = canvas.getContext('2d');
  ctx.drawImage(state.image, 0, 0);
  // Outlines: object pixels with a 4-neighbour of another owner.
  const pixels = ctx.getImageData(0, 0, w, h);
  const data = pixels.data, owner = state.owner;
  const colours = scene.objects.map(colourOf);
  for (let r = 0; r < h; ++r) {
    for (let c = 0; c < w; ++c) {
      const i = r * w + c, o = owner[i];
      if (o < 0) continue;
      const edge = c === 0 || c === w - 1 || r === 0 || r === h - 1 || owner[i - 1] !== o ||
          owner[i + 1] !== o || owner[i - w] !== o || owner[i + w] !== o;
      if (o === state.selected && !edge) {
        const k = colours[o];
        for (let j = 0; j < 3; ++j) data[4 * i + j] = (data[4 * i + j] + k[j]) >> 1;
      }
      if (!edge) continue;
      const k = colours[o];
      for (const [dr, dc] of [[0, 0], [0, 1], [1, 0]]) {
        const rr = r + dr, cc = c + dc;
        if (rr >= h || cc >= w) continue;
        const q = 4 * (rr * w + cc);
        data[q] = k[0];
        data[q + 1] = k[1];
        data[q + 2] = k[2];
      }
    }
  }
  ctx.putImageData(pixels, 0, 0);
  ctx.font = 'bold 13px sans-serif';
  for (const object of scene.objects) {
    if (!object.box) continue;
    const text = `${object.index} ${answerText(object)}`;
    const width = ctx.measureText(text).width + 8;
    let x = object.box[0], y = object.box[1] - 18;
    if (y < 0) y = object.box[3] + 2;
    x = Math.max(0, Math.min(x, w - width));
    ctx.fillStyle = css(colourOf(object));
    ctx.fillRect(x, y, width, 17);
    ctx.fillStyle = object.unknown ? '#000' : '#fff';
    ctx.fillText(text, x + 4, y + 13);
    if (object.index === state.selected) {
      ctx.strokeStyle = '#fff';
      ctx.lineWidth = 2;
      ctx.setLineDash([4, 3]);
      ctx.strokeRect(object.box[0] - 2, object.box[1] - 2, object.box[2] - object.box[0] + 4,
                     object.box[3] - object.box[1] + 4);
      ctx.setLineDash([]);
    }
  }
}

// The object under image pixel (x, y): its mask, else the smallest box containing it.
function objectAt(x, y) {
  const scene = state.scene;
  const w = scene.image.width;
  const o = state.owner[y * w + x];
  if (o >= 0) return o;
  let best = -1, bestArea = Infinity;
  for (const object of scene.objects) {
    const b = object.box;
    if (!b || x < b[0] || x > b[2] || y < b[1] || y > b[3]) continue;
    const area = (b[2] - b[0] + 1) * (b[3] - b[1] + 1);
    if (area < bestArea) {
      best = object.index;
      bestArea = area;
    }
  }
  return best;
}

$('image-canvas').addEventListener('click', (event) => {
  if (!state.scene) return;
  const canvas = event.currentTarget;
  const rect = canvas.getBoundingClientRect();
  const x = Math.floor((event.clientX - rect.left) * canvas.width / rect.width);
  const y = Math.floor((event.clientY - rect.top) * canvas.height / rect.height);
  const o = objectAt(x, y);
  if (o < 0) {
    message('No object there: click inside an outline.');
    return;
  }
  select(o);
});

function select(index) {
  state.selected = index;
  const object = state.scene.objects[index];
  const panel = $('object-panel');
  panel.hidden = false;
  panel.dataset.object = index;
  $('object-title').textContent = `Object ${index} (${object.points} points): ${answerText(object)}`;
  $('object-ranking').textContent = object.ranking.length
      ? 'nearest: ' + object.ranking.map((r) => `${r.category} ${r.distance.toFixed(3)}`).join(', ')
      : (object.teachable ? 'Nothing is known yet.' : 'Too few points to teach.');
  $('correct-button').hidden = object.unknown;
  $('correct-button').textContent = object.unknown ? 'Correct' : `Not ${object.category}: correct it`;
  $('teach-button').disabled = !object.teachable;
  const input = $('category-input');
  input.value = '';
  input.focus();
  drawImage();
  colourPoints();
}

async function change(kind) {
  if (state.busy || state.selected < 0) return;
  const category = $('category-input').value.trim();
  if (!category) {
    message('Type or pick a category name.', 'error');
    return;
  }
  state.busy = true;
  const started = performance.now();
  try {
    const result = await post(`/api/${kind}`,
                              {scene: state.scene.name, object: state.selected, category});
    const done = result.taught || result.corrected;
    await afterChange(result);
    const ms = performance.now() - started;
    message(`${kind === 'teach' ? 'Taught' : 'Corrected'} object ${done.object} as ${done.category}` +
            (done.created ? ' (new category)' : '') +
            `: ${done.instances} instances; every answer updated in ${ms.toFixed(0)} ms ` +
            `(server ${done.round_trip_ms.toFixed(0)} ms).`, 'ok');
  } catch (error) {
    message(error.status === 503 ? `Busy, try again: ${error.message}` : error.message, 'error');
  } finally {
    state.busy = false;
  }
}

$('name-form').addEventListener('submit', (event) => {
  event.preventDefault();
  change('teach');
});
$('correct-button').addEventListener('click', () => change('correct'));

$('upload-input').addEventListener('change', async (event) => {
  const file = event.target.files[0];
  if (!file) return;
  message(`Uploading ${file.name}...`);
  try {
    const name = file.name.replace(/[^A-Za-z0-9._+-]/g, '_');
    const scene = await api(`/api/scenes?name=${encodeURIComponent(name)}`, {
      method: 'POST',
      headers: {'Content-Type': 'application/octet-stream'},
      body: file,
    });
    await loadScenes();
    await openScene(scene.name);
  } catch (error) {
    message(`Upload refused: ${error.message}`, 'error');
  } finally {
    event.target.value = '';
  }
});

// ---- the 3D view (three.js from Debian's libjs-three, served by oe3d serve) ----

function setupThree() {
  const container = $('three-view');
  if (typeof THREE === 'undefined') {
    $('three-caption').textContent = 'No 3D view: three.js (libjs-three) is not installed.';
    return null;
  }
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({antialias: false, preserveDrawingBuffer: true});
  } catch (error) {
    $('three-caption').textContent = 'No 3D view: this browser has no WebGL.';
    return null;
  }
  renderer.setSize(container.clientWidth, container.clientHeight);
  container.append(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x111111);
  const camera = new THREE.PerspectiveCamera(50, container.clientWidth / container.clientHeight,
                                             0.01, 100);
  camera.position.set(0, 0, 0);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  const view = {renderer, scene, camera, controls, points: null, base: null, owner: null};
  controls.addEventListener('change', () => renderer.render(scene, camera));
  renderer.render(scene, camera);
  return view;
}

async function loadPoints(sceneJson) {
  const view = state.three;
  if (!view) return;
  const response = await fetch(`/api/scenes/${encodeURIComponent(sceneJson.name)}/points`);
  if (!response.ok) return;
  const buffer = await response.arrayBuffer();
  if (!state.scene || state.scene.name !== sceneJson.name) return;
  const n = new DataView(buffer).getUint32(0, true);
  const xyz = new Float32Array(buffer, 4, 3 * n);
  const rgb = new Uint8Array(buffer, 4 + 12 * n, 3 * n);
  const owner = new Int16Array(buffer, 4 + 15 * n + (n % 2), n);
  // The camera's frame (x right, y down, z ahead) as three.js's (y up, looking along -z).
  const positions = new Float32Array(3 * n);
  for (let i = 0; i < n; ++i) {
    positions[3 * i] = xyz[3 * i];
    positions[3 * i + 1] = -xyz[3 * i + 1];
    positions[3 * i + 2] = -xyz[3 * i + 2];
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(3 * n), 3));
  const material = new THREE.PointsMaterial({size: 2, sizeAttenuation: false, vertexColors: true});
  if (view.points) {
    view.scene.remove(view.points);
    view.points.geometry.dispose();
  }
  view.points = new THREE.Points(geometry, material);
  view.base = rgb;
  view.owner = owner;
  view.scene.add(view.points);
  // Look at the objects from the sensor.
  let cx = 0, cy = 0, cz = 0;
  const objects = sceneJson.objects;
  for (const o of objects) {
    cx += o.centroid[0];
    cy += o.centroid[1];
    cz += o.centroid[2];
  }
  if (objects.length) {
    cx /= objects.length;
    cy /= objects.length;
    cz /= objects.length;
  } else {
    cz = 1;
  }
  view.camera.position.set(0, 0, 0);
  view.controls.target.set(cx, -cy, -cz);
  view.controls.update();
  colourPoints();
}

function colourPoints() {
  const view = state.three;
  if (!view || !view.points || !state.scene) return;
  const colours = view.points.geometry.getAttribute('color');
  const objects = state.scene.objects;
  const k = objects.map(colourOf);
  const n = view.owner.length;
  for (let i = 0; i < n; ++i) {
    let r = view.base[3 * i], g = view.base[3 * i + 1], b = view.base[3 * i + 2];
    const o = view.owner[i];
    if (o >= 0 && o < objects.length) {
      const w = o === state.selected ? 0.7 : 0.35;
      r = r * (1 - w) + k[o][0] * w;
      g = g * (1 - w) + k[o][1] * w;
      b = b * (1 - w) + k[o][2] * w;
    } else if (o === -1) {
      r *= 0.5;
      g *= 0.5;
      b *= 0.5;
    }
    colours.array[3 * i] = r / 255;
    colours.array[3 * i + 1] = g / 255;
    colours.array[3 * i + 2] = b / 255;
  }
  colours.needsUpdate = true;
  view.renderer.render(view.scene, view.camera);
}

// ---- start ----

async function start() {
  state.three = setupThree();
  try {
    await loadStatus();
    await loadCategories();
    await loadScenes();
    document.body.dataset.ready = '1';
  } catch (error) {
    message(error.message, 'error');
  }
}

start();
