// loadplan's view: plays a trajectory of a robot in its scene (data written by
// `loadplan plan` and `loadplan view` into the page). World frame z up, metres, seconds.
// The address #t=SECONDS opens it paused at that time, &show=collision or &show=checked
// with that geometry. Scripting: window.loadplanView.seek(t), .state(), .probe(); the
// body's data-ready is "true" once the first frame is drawn, data-t and data-show say
// what is shown.
(() => {
  'use strict';
  const T = THREE;
  const data = JSON.parse(document.getElementById('loadplan-data').textContent);
  const frames = data.frames;
  const linkCount = frames.links.length;
  const frameCount = frames.t.length;
  const start = data.start;
  const end = data.start + data.duration;
  const check = data.check;
  const $ = (id) => document.getElementById(id);

  // ---- geometry ----------------------------------------------------------------------
  function bytes(b64) {
    const s = atob(b64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
    return out;
  }
  function meshGeometry(m) {
    const pb = bytes(m.positions);
    const q = new Uint16Array(pb.buffer, 0, pb.length / 2);
    const positions = new Float32Array(q.length);
    for (let i = 0; i < q.length; i++) {
      const a = i % 3;
      positions[i] = m.min[a] + (m.size[a] * q[i]) / 65535;
    }
    const ib = bytes(m.indices);
    const indices = m.wide
      ? new Uint32Array(ib.buffer, 0, ib.length / 4)
      : new Uint16Array(ib.buffer, 0, ib.length / 2);
    const g = new T.BufferGeometry();
    g.setAttribute('position', new T.BufferAttribute(positions, 3));
    g.setIndex(new T.BufferAttribute(indices, 1));
    g.computeVertexNormals();
    return g;
  }
  function place(object, p) {
    object.position.set(p[0], p[1], p[2]);
    object.quaternion.set(p[3], p[4], p[5], p[6]);
  }

  const scene = new T.Scene();
  scene.background = new T.Color(0xf4f5f7);
  scene.add(new T.HemisphereLight(0xffffff, 0x8a8f99, 2.2));
  const sun = new T.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, -2, 6);
  scene.add(sun);

  const RED = new T.Color(0xe0332b);
  const BASE = { link: 0xe8a33d, attached: 0x7f93a8, obstacle: 0xb7bcc4 };
  const linkGroups = frames.links.map(() => {
    const g = new T.Group();
    scene.add(g);
    return g;
  });
  const bodies = data.bodies.map((b) => {
    const color = new T.Color(BASE[b.kind]);
    if (b.kind === 'link' && b.color) color.setRGB(b.color[0], b.color[1], b.color[2]);
    const solid = new T.MeshStandardMaterial({
      color, roughness: 0.65, metalness: 0.05, flatShading: true, side: T.DoubleSide,
    });
    const hull = new T.MeshStandardMaterial({
      color, roughness: 0.8, transparent: true, opacity: 0.55, flatShading: true,
      side: T.DoubleSide, depthWrite: false,
    });
    const holder = b.link === null || b.link === undefined ? scene : linkGroups[b.link];
    const group = (meshes, material) => {
      const g = new T.Group();
      for (const m of meshes) {
        const mesh = new T.Mesh(meshGeometry(m), material);
        place(mesh, m.pose);
        g.add(mesh);
      }
      holder.add(g);
      return g;
    };
    return {
      name: b.name, color, solid, hull,
      groups: {
        visual: b.visual.length ? group(b.visual, solid) : null,
        collision: group(b.collision, solid),
        checked: group(b.checked, hull),
      },
    };
  });
  const maxDilation = Math.max(0, ...data.bodies.map((b) => b.dilation));

  function showGeometry(mode) {
    document.body.dataset.show = mode;
    for (const b of bodies) {
      const shown = mode === 'visual' ? b.groups.visual || b.groups.collision : b.groups[mode];
      for (const g of Object.values(b.groups)) if (g) g.visible = g === shown;
    }
    $('notes').querySelectorAll('.hull-note').forEach((n) => n.remove());
    if (mode === 'checked' && maxDilation > 0) {
      const li = document.createElement('li');
      li.className = 'hull-note';
      li.textContent = `Checked hulls are drawn without their dilation (at most ${(maxDilation * 1e3).toFixed(2)} mm): the checked body is every point within it of the hull.`;
      $('notes').appendChild(li);
    }
  }

  // The TCP path, the key frames, the nearest pair.
  const path = new T.BufferGeometry();
  path.setAttribute('position', new T.BufferAttribute(new Float32Array(frames.tcp), 3));
  scene.add(new T.Line(path, new T.LineBasicMaterial({ color: 0xb02fb0 })));

  // Frame the robot at the start, its path and its keys (fitting the whole scene would
  // leave the arm small beside a large floor).
  for (let i = 0; i < linkCount; i++) place(linkGroups[i], frames.poses.slice(i * 7, i * 7 + 7));
  const box = new T.Box3();
  for (const g of linkGroups) box.expandByObject(g);
  for (let k = 0; k < frames.tcp.length; k += 3) {
    box.expandByPoint(new T.Vector3(frames.tcp[k], frames.tcp[k + 1], frames.tcp[k + 2]));
  }
  if (box.isEmpty()) box.setFromObject(scene);
  const center = box.getCenter(new T.Vector3());
  const radius = Math.max(0.3, box.getSize(new T.Vector3()).length() / 2);
  const axisLength = Math.min(0.15, 0.06 * radius);
  const labels = [];
  function label(text, cls) {
    const el = document.createElement('div');
    el.className = 'label' + (cls ? ' ' + cls : '');
    el.textContent = text;
    $('labels').appendChild(el);
    return el;
  }
  for (const key of data.keys) {
    const axes = new T.BufferGeometry();
    const L = axisLength;
    axes.setAttribute('position', new T.BufferAttribute(new Float32Array(
      [0, 0, 0, L, 0, 0, 0, 0, 0, 0, L, 0, 0, 0, 0, 0, 0, L]), 3));
    axes.setAttribute('color', new T.BufferAttribute(new Float32Array(
      [0.9, 0.1, 0.1, 0.9, 0.1, 0.1, 0.1, 0.7, 0.1, 0.1, 0.7, 0.1, 0.1, 0.2, 0.9, 0.1, 0.2, 0.9]), 3));
    const frame = new T.LineSegments(axes, new T.LineBasicMaterial({ vertexColors: true }));
    place(frame, key.pose);
    scene.add(frame);
    labels.push({ el: label(key.name), at: new T.Vector3(key.pose[0], key.pose[1], key.pose[2]) });
  }
  const nearestGeometry = new T.BufferGeometry();
  nearestGeometry.setAttribute('position', new T.BufferAttribute(new Float32Array(6), 3));
  const nearestLine = new T.Line(nearestGeometry, new T.LineBasicMaterial({ color: 0xd35400 }));
  nearestLine.frustumCulled = false;
  scene.add(nearestLine);
  const distanceLabel = { el: label('', 'distance'), at: new T.Vector3() };
  labels.push(distanceLabel);

  const grid = new T.GridHelper(2 * Math.ceil(radius + 1), 2 * Math.ceil(radius + 1), 0xb0b5bd, 0xd5d9de);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(Math.round(center.x), Math.round(center.y), Math.min(0, box.min.z));
  scene.add(grid);

  // ---- camera ------------------------------------------------------------------------
  const stage = $('stage');
  const renderer = new T.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  stage.insertBefore(renderer.domElement, stage.firstChild);
  const camera = new T.PerspectiveCamera(40, 1, 0.01, 100 * radius);
  camera.up.set(0, 0, 1);
  const controls = new T.OrbitControls(camera, renderer.domElement);
  const VIEWS = {
    oblique: [2.0, -2.4, 1.4],
    front: [3.4, 0, 0.3], // from +x, looking along -x
    side: [0, -3.4, 0.3], // from -y, looking along +y
    top: [0, -0.001, 3.4], // from +z, x to the right
  };
  function view(name) {
    const d = VIEWS[name];
    camera.position.set(center.x + d[0] * radius, center.y + d[1] * radius, center.z + d[2] * radius);
    controls.target.copy(center);
    controls.update();
    draw();
  }
  function resize() {
    const w = Math.max(1, stage.clientWidth);
    const h = Math.max(1, stage.clientHeight);
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    draw();
  }

  // ---- time --------------------------------------------------------------------------
  let now = start;
  let playing = false;
  let speed = 1;
  const p0 = new T.Vector3();
  const p1 = new T.Vector3();
  const q0 = new T.Quaternion();
  const q1 = new T.Quaternion();

  // The frame k with t[k] <= t < t[k + 1] (the last but one at the end), and the fraction.
  function locate(t) {
    let lo = 0;
    let hi = frameCount - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (frames.t[mid] <= t) lo = mid; else hi = mid;
    }
    if (frameCount === 1) return [0, 0];
    const span = frames.t[lo + 1] - frames.t[lo];
    return [lo, span > 0 ? Math.min(1, Math.max(0, (t - frames.t[lo]) / span)) : 0];
  }

  function colliding(t) {
    const names = new Set();
    const pairs = [];
    for (const c of check.collisions) {
      if (c.t_start <= t && t <= c.t_end) {
        names.add(c.pair[0]);
        names.add(c.pair[1]);
        pairs.push(c.pair);
      }
    }
    return { names, pairs };
  }

  let readout = null;
  function seek(t) {
    now = Math.min(end, Math.max(start, Number(t)));
    const [k, f] = locate(now);
    const k1 = Math.min(frameCount - 1, k + 1);
    for (let i = 0; i < linkCount; i++) {
      const a = (k * linkCount + i) * 7;
      const b = (k1 * linkCount + i) * 7;
      const P = frames.poses;
      p0.set(P[a], P[a + 1], P[a + 2]);
      p1.set(P[b], P[b + 1], P[b + 2]);
      q0.set(P[a + 3], P[a + 4], P[a + 5], P[a + 6]);
      q1.set(P[b + 3], P[b + 4], P[b + 5], P[b + 6]);
      linkGroups[i].position.lerpVectors(p0, p1, f);
      linkGroups[i].quaternion.slerpQuaternions(q0, q1, f);
    }
    // No checked pair at all: no clearance (null in the data).
    const c0 = frames.clearance[k] ?? Infinity;
    const clearance = f === 0 ? c0 : c0 + f * ((frames.clearance[k1] ?? Infinity) - c0);
    const nearest = f < 0.5 ? k : k1;
    const pairIndex = frames.nearest[nearest];
    const w = frames.witness.slice(nearest * 6, nearest * 6 + 6);
    const positions = nearestGeometry.attributes.position;
    positions.array.set(w);
    positions.needsUpdate = true;
    nearestLine.visible = pairIndex >= 0;
    distanceLabel.at.set((w[0] + w[3]) / 2, (w[1] + w[4]) / 2, (w[2] + w[5]) / 2);
    distanceLabel.el.textContent = `${(clearance * 1e3).toFixed(2)} mm`;
    distanceLabel.el.style.display = pairIndex >= 0 ? '' : 'none';

    const hit = colliding(now);
    for (const b of bodies) {
      const c = hit.names.has(b.name) ? RED : b.color;
      b.solid.color.copy(c);
      b.hull.color.copy(c);
    }
    const pair = pairIndex >= 0 ? frames.pairs[pairIndex] : null;
    readout = { t: now, clearance, pair, colliding: hit.pairs };
    const el = $('clearance');
    el.textContent = Number.isFinite(clearance) ? `${(clearance * 1e3).toFixed(2)} mm` : 'no pairs';
    el.dataset.value = String(clearance);
    $('pair').textContent = pair ? `(${pair[0]} / ${pair[1]})` : '';
    $('readout').classList.toggle('collision', clearance < check.margin || hit.pairs.length > 0);
    $('time').textContent = `t = ${now.toFixed(3)} s / ${end.toFixed(3)} s`;
    $('slider').value = String(Math.round((1000 * (now - start)) / Math.max(1e-12, data.duration)));
    drawChart();
    draw();
    document.body.dataset.t = String(now);
  }

  function draw() {
    renderer.render(scene, camera);
    const w = renderer.domElement.clientWidth;
    const h = renderer.domElement.clientHeight;
    const v = new T.Vector3();
    for (const l of labels) {
      v.copy(l.at).project(camera);
      const behind = v.z > 1;
      l.el.style.left = `${((v.x + 1) / 2) * w}px`;
      l.el.style.top = `${((1 - v.y) / 2) * h}px`;
      l.el.style.visibility = behind ? 'hidden' : 'visible';
    }
  }

  // ---- the clearance chart -------------------------------------------------------------
  const chart = $('chart');
  const ctx = chart.getContext('2d');
  const pad = { l: 60, r: 8, t: 10, b: 24 };
  const finite = frames.clearance.filter(Number.isFinite);
  const cMin = Math.min(0, ...finite, Number.isFinite(check.min_clearance) ? check.min_clearance : 0);
  const cMax = Math.max(check.margin * 2, 0.01, ...finite);
  const xOf = (t) => pad.l + ((t - start) / Math.max(1e-12, data.duration)) * (chart.width - pad.l - pad.r);
  const yOf = (c) => chart.height - pad.b - ((c - cMin) / Math.max(1e-12, cMax - cMin)) * (chart.height - pad.t - pad.b);
  function drawChart() {
    const W = chart.width;
    const H = chart.height;
    ctx.clearRect(0, 0, W, H);
    ctx.fillStyle = 'rgba(224,51,43,0.18)';
    for (const c of check.collisions) ctx.fillRect(xOf(c.t_start), pad.t, Math.max(1, xOf(c.t_end) - xOf(c.t_start)), H - pad.t - pad.b);
    ctx.strokeStyle = '#9aa1a9';
    ctx.lineWidth = 1;
    ctx.strokeRect(pad.l, pad.t, W - pad.l - pad.r, H - pad.t - pad.b);
    ctx.fillStyle = '#4a525a';
    ctx.font = '11px system-ui, sans-serif';
    ctx.textAlign = 'right';
    for (const c of [cMin, check.margin, cMax]) ctx.fillText(`${(c * 1e3).toFixed(0)} mm`, pad.l - 4, yOf(c) + 4);
    ctx.textAlign = 'center';
    ctx.fillText(`${start.toFixed(1)} s`, xOf(start) + 10, H - 8);
    ctx.fillText(`${end.toFixed(2)} s`, xOf(end) - 16, H - 8);
    const hline = (c, style, dash) => {
      ctx.strokeStyle = style;
      ctx.setLineDash(dash);
      ctx.beginPath();
      ctx.moveTo(pad.l, yOf(c));
      ctx.lineTo(W - pad.r, yOf(c));
      ctx.stroke();
      ctx.setLineDash([]);
    };
    hline(check.margin, '#c0392b', [4, 3]);
    if (check.certified && check.clear) hline(check.min_clearance, '#2e86c1', [2, 2]);
    ctx.strokeStyle = '#1d232a';
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    for (let k = 0; k < frameCount; k++) {
      if (!Number.isFinite(frames.clearance[k])) continue;
      const x = xOf(frames.t[k]);
      const y = yOf(frames.clearance[k]);
      if (k === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    }
    ctx.stroke();
    ctx.strokeStyle = '#d35400';
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(xOf(now), pad.t);
    ctx.lineTo(xOf(now), H - pad.b);
    ctx.stroke();
  }
  function chartSeek(event) {
    const r = chart.getBoundingClientRect();
    const x = ((event.clientX - r.left) / r.width) * chart.width;
    pause();
    seek(start + ((x - pad.l) / (chart.width - pad.l - pad.r)) * data.duration);
    remember();
  }

  // ---- controls ----------------------------------------------------------------------
  let last = null;
  function tick(stamp) {
    if (playing) {
      if (last !== null) {
        let t = now + ((stamp - last) / 1000) * speed;
        if (t > end) t = start + ((t - start) % Math.max(1e-12, data.duration));
        seek(t);
      }
      last = stamp;
      requestAnimationFrame(tick);
    }
  }
  function play() {
    if (playing) return;
    if (now >= end) seek(start);
    playing = true;
    last = null;
    $('play').textContent = 'Pause';
    requestAnimationFrame(tick);
  }
  function pause() {
    playing = false;
    $('play').textContent = 'Play';
  }
  // Keeps the address pointing at the instant shown, for a link to send.
  function remember() {
    const show = $('geometry').value;
    history.replaceState(null, '', `#t=${now.toFixed(3)}${show === 'visual' ? '' : `&show=${show}`}`);
  }
  // The address's #t=SECONDS (null without one) and &show=visual|collision|checked.
  function hashTime() {
    const m = /(?:^#|&)t=([-+0-9.eE]+)/.exec(location.hash);
    const t = m ? Number(m[1]) : NaN;
    return Number.isFinite(t) ? t : null;
  }
  function hashShow() {
    const m = /(?:^#|&)show=(visual|collision|checked)/.exec(location.hash);
    return m ? m[1] : null;
  }
  function followHash() {
    const show = hashShow();
    if (show) {
      $('geometry').value = show;
      showGeometry(show);
    }
    const t = hashTime();
    if (t !== null) {
      pause();
      seek(t);
    } else if (show) {
      draw();
    }
  }

  $('title').textContent = data.title;
  $('play').addEventListener('click', () => { if (playing) { pause(); remember(); } else play(); });
  $('slider').addEventListener('input', (e) => {
    pause();
    seek(start + (Number(e.target.value) / 1000) * data.duration);
    remember();
  });
  $('speed').addEventListener('change', (e) => { speed = Number(e.target.value); });
  $('geometry').addEventListener('change', (e) => {
    showGeometry(e.target.value);
    draw();
    if (!playing) remember();
  });
  document.querySelectorAll('[data-view]').forEach((b) => b.addEventListener('click', () => view(b.dataset.view)));
  chart.addEventListener('click', chartSeek);
  controls.addEventListener('change', draw);
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Space' && e.target === document.body) {
      e.preventDefault();
      $('play').click();
    }
  });
  window.addEventListener('hashchange', followHash);
  new ResizeObserver(resize).observe(stage);

  const summary = !Number.isFinite(check.min_measured)
    ? 'No pair to check: nothing here can collide.'
    : check.clear
    ? (check.certified
      ? `Certified clear: every checked pair stays at least ${(check.min_clearance * 1e3).toFixed(2)} mm apart over ${data.duration.toFixed(3)} s (margin ${(check.margin * 1e3).toFixed(1)} mm, blue dotted); nearest measured ${(check.min_measured * 1e3).toFixed(2)} mm at t = ${check.at_time.toFixed(3)} s (${check.pair.join(' / ')}).`
      : `Clear at every sample: nearest ${(check.min_measured * 1e3).toFixed(2)} mm at t = ${check.at_time.toFixed(3)} s (margin ${(check.margin * 1e3).toFixed(1)} mm).`)
    : `Collision: ${check.collisions.length} interval(s) closer than the margin (${(check.margin * 1e3).toFixed(1)} mm), drawn red.`;
  $('summary').textContent = summary;
  for (const c of check.collisions) {
    const li = document.createElement('li');
    li.textContent = `${c.t_start.toFixed(3)} s to ${c.t_end.toFixed(3)} s: ${c.pair[0]} / ${c.pair[1]}, closest ${(c.min_distance * 1e3).toFixed(2)} mm at ${c.at_time.toFixed(3)} s`;
    li.addEventListener('click', () => { pause(); seek(c.at_time); remember(); });
    $('collisions').appendChild(li);
  }
  for (const n of data.notes) {
    const li = document.createElement('li');
    li.textContent = n;
    $('notes').appendChild(li);
  }

  showGeometry('visual');
  resize();
  view('oblique');
  seek(start);
  followHash();
  if (hashTime() === null) play();

  window.loadplanView = {
    /** Pauses and shows time t (seconds). */
    seek(t) { pause(); seek(t); return readout; },
    /** What is shown: time, nearest-pair clearance (m) and pair, colliding pairs. */
    state() { return readout; },
    /** The canvas scaled to w x h pixels: RGB triples, row by row from the top. */
    probe(w = 96, h = 64) {
      draw();
      const c = document.createElement('canvas');
      c.width = w;
      c.height = h;
      const g = c.getContext('2d');
      g.drawImage(renderer.domElement, 0, 0, w, h);
      const px = g.getImageData(0, 0, w, h).data;
      const rgb = [];
      for (let i = 0; i < px.length; i += 4) rgb.push(px[i], px[i + 1], px[i + 2]);
      return rgb;
    },
  };
  document.body.dataset.ready = 'true';
})();
