// baloco viewer: places the scene computed by baloco.view.scene with three.js (THREE, inlined before this).
// URL fragment: #t=SECONDS&cones=1&forces=0&zmp=0&labels=0&robot=0&info=0&play=1
(function () {
  "use strict";
  const DATA = JSON.parse(document.getElementById("baloco-data").textContent);
  const C = DATA.colors;
  const UP = new THREE.Vector3(0, 0, 1);
  const params = new URLSearchParams(location.hash.replace(/^#/, ""));

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  document.getElementById("baloco-canvas").appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(C.background);
  scene.add(new THREE.AmbientLight(0xffffff, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.8);
  sun.position.set(2, -3, 5);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
  camera.up.copy(UP);

  const basic = (color, extra) => new THREE.MeshBasicMaterial(Object.assign({ color: color }, extra || {}));
  const vec = (a) => new THREE.Vector3(a[0], a[1], a[2]);
  const groups = {};
  function group(name) {
    const g = new THREE.Group();
    g.name = name;
    scene.add(g);
    groups[name] = g;
    return g;
  }

  // ---- text labels: canvas sprites, a constant size in the scene ----
  const labelTexts = []; // every label drawn, written to the page's data-labels for headless checks
  function label(text, position, color, height) {
    labelTexts.push(text);
    const pad = 6, font = 28;
    const canvas = document.createElement("canvas");
    const ctx = canvas.getContext("2d");
    ctx.font = font + "px sans-serif";
    canvas.width = Math.ceil(ctx.measureText(text).width) + 2 * pad;
    canvas.height = font + 2 * pad;
    ctx.font = font + "px sans-serif";
    ctx.fillStyle = "rgba(255,255,255,0.75)";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.fillStyle = color || "#333333";
    ctx.textBaseline = "middle";
    ctx.fillText(text, pad, canvas.height / 2);
    const texture = new THREE.CanvasTexture(canvas);
    texture.colorSpace = THREE.SRGBColorSpace;
    const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false }));
    const h = height || 0.035;
    sprite.scale.set((h * canvas.width) / canvas.height, h, 1);
    sprite.center.set(0, 0);
    sprite.position.copy(position);
    sprite.renderOrder = 10;
    return sprite;
  }

  function orient(object, normal) {
    object.quaternion.setFromUnitVectors(UP, vec(normal).normalize());
  }

  // what a raised foot stands on: a block from the ground up to its patch
  function block(points) {
    const top = points.map(vec), bottom = top.map((p) => new THREE.Vector3(p.x, p.y, 0));
    const corners = top.concat(bottom), index = [];
    for (let i = 0; i < 4; i++) {
      const j = (i + 1) % 4;
      index.push(i, j, 4 + j, i, 4 + j, 4 + i);
    }
    const geometry = new THREE.BufferGeometry().setFromPoints(corners);
    geometry.setIndex(index);
    const g = new THREE.Group();
    g.add(new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({ color: C.block, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false })));
    const edges = [];
    for (let i = 0; i < 4; i++) edges.push(top[i], bottom[i], bottom[i], bottom[(i + 1) % 4]);
    g.add(new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(edges), new THREE.LineBasicMaterial({ color: C.normal })));
    return g;
  }
  // what a hand rests on: a square of the surface, across the normal, just behind the contact
  function backing(s) {
    const square = new THREE.Mesh(new THREE.PlaneGeometry(0.3, 0.3), new THREE.MeshBasicMaterial({ color: C.hand, transparent: true, opacity: 0.25, side: THREE.DoubleSide, depthWrite: false }));
    orient(square, s.normal);
    square.position.copy(vec(s.position).sub(vec(s.normal).normalize().multiplyScalar(0.005)));
    return square;
  }

  // ---- terrain: the scenario's solid boxes and rails; their world geometry goes to data-terrain for checks ----
  const terrain = group("terrain");
  const TERRAIN = DATA.terrain || [];
  const solids = [];
  TERRAIN.forEach((t) => {
    let mesh, ends;
    if (t.kind === "box") {
      mesh = new THREE.Mesh(new THREE.BoxGeometry(t.size[0], t.size[1], t.size[2]), new THREE.MeshLambertMaterial({ color: C.block, transparent: true, opacity: 0.55, depthWrite: false }));
      mesh.position.copy(vec(t.center));
      mesh.rotation.z = t.yaw;
    } else {
      const a = vec(t.from), b = vec(t.to), length = a.distanceTo(b);
      mesh = new THREE.Mesh(new THREE.CylinderGeometry(t.radius, t.radius, length, 24), new THREE.MeshLambertMaterial({ color: C.rail }));
      mesh.position.copy(a.clone().add(b).multiplyScalar(0.5));
      mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
      ends = [new THREE.Vector3(0, -length / 2, 0), new THREE.Vector3(0, length / 2, 0)];
    }
    mesh.name = t.name;
    terrain.add(mesh);
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(mesh.geometry, 30), new THREE.LineBasicMaterial({ color: C.normal }));
    edges.position.copy(mesh.position);
    edges.quaternion.copy(mesh.quaternion);
    terrain.add(edges);
    solids.push({ mesh: mesh, ends: ends, kind: t.kind });
  });
  function terrainState() {
    terrain.updateMatrixWorld(true);
    return solids.map((s) => {
      if (s.kind === "cylinder") return { name: s.mesh.name, kind: s.kind, ends: s.ends.map((p) => p.clone().applyMatrix4(s.mesh.matrixWorld).toArray()) };
      const box = s.mesh.geometry.boundingBox || (s.mesh.geometry.computeBoundingBox(), s.mesh.geometry.boundingBox);
      const corners = [0, 1, 2, 3, 4, 5, 6, 7].map((k) => new THREE.Vector3(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y, k & 4 ? box.max.z : box.min.z).applyMatrix4(s.mesh.matrixWorld).toArray());
      return { name: s.mesh.name, kind: s.kind, corners: corners };
    });
  }

  // ---- contact surfaces, normals and friction cones ----
  const surfaces = group("surfaces"), labels = group("labels"), cones = group("cones");
  const patches = [];
  DATA.supports.forEach((s) => {
    const color = s.role === "hand" ? C.hand : C.foot;
    const material = basic(color, { side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: -1 });
    let mesh;
    if (s.kind === "rectangle") {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute("position", new THREE.Float32BufferAttribute(s.points.flat(), 3));
      geometry.setIndex([0, 1, 2, 0, 2, 3]);
      mesh = new THREE.Mesh(geometry, material);
    } else {
      mesh = new THREE.Group();
      s.points.forEach((p) => {
        const disc = new THREE.Mesh(new THREE.CircleGeometry(0.03, 32), material);
        disc.position.copy(vec(p));
        orient(disc, s.normal);
        mesh.add(disc);
      });
    }
    surfaces.add(mesh);
    if (s.role === "foot" && s.position[2] > 1e-3 && !TERRAIN.length) surfaces.add(block(s.points)); // the terrain holds it
    if (s.role === "hand") surfaces.add(backing(s));
    patches.push({ support: s, material: material, color: new THREE.Color(color) });
    const centre = vec(s.position);
    const arrow = new THREE.ArrowHelper(vec(s.normal).normalize(), centre, 0.12, C.normal, 0.03, 0.015);
    surfaces.add(arrow);
    labels.add(label(s.label + ` (${s.start.toFixed(1)}–${s.end.toFixed(1)} s)`, centre.clone().add(new THREE.Vector3(0, 0, 0.02)), "#333333", 0.04));
    if (s.friction !== null) {
      const coneHeight = 0.08, radius = coneHeight * s.friction;
      const material = new THREE.MeshBasicMaterial({ color: C.cone, transparent: true, opacity: 0.18, side: THREE.DoubleSide, depthWrite: false });
      s.points.forEach((p) => {
        // apex at the point, opening along the normal: the forces the contact can push with
        const geometry = new THREE.ConeGeometry(radius, coneHeight, 24, 1, true);
        geometry.rotateX(-Math.PI / 2);
        geometry.translate(0, 0, coneHeight / 2);
        const cone = new THREE.Mesh(geometry, material);
        cone.position.copy(vec(p));
        orient(cone, s.normal);
        cones.add(cone);
        const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geometry, 30), new THREE.LineBasicMaterial({ color: C.cone }));
        edges.position.copy(cone.position);
        edges.quaternion.copy(cone.quaternion);
        cones.add(edges);
      });
    }
  });

  // ---- ground grid in the x-y plane ----
  const bounds = new THREE.Box3();
  DATA.supports.forEach((s) => s.points.forEach((p) => bounds.expandByPoint(vec(p))));
  DATA.trajectories.forEach((tr) => tr.com.forEach((p) => bounds.expandByPoint(vec(p))));
  if (bounds.isEmpty()) bounds.expandByPoint(new THREE.Vector3(0, 0, 0));
  const size = bounds.getSize(new THREE.Vector3());
  const centre = bounds.getCenter(new THREE.Vector3());
  const span = Math.max(1, Math.ceil(Math.max(size.x, size.y) + 1));
  const grid = new THREE.GridHelper(span, span * 10, 0xbbbbbb, 0xe4e4e4);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(Math.round(centre.x * 10) / 10, Math.round(centre.y * 10) / 10, Math.min(0, bounds.min.z) - 0.001);
  scene.add(grid);
  const axes = new THREE.AxesHelper(0.2);
  scene.add(axes);

  // ---- trajectories ----
  const trajectories = DATA.trajectories.map((tr) => {
    const g = group("trajectory:" + tr.label);
    const points = tr.com.map(vec);
    if (points.length > 1) {
      const path = new THREE.CurvePath();
      for (let i = 0; i + 1 < points.length; i++) path.add(new THREE.LineCurve3(points[i], points[i + 1]));
      g.add(new THREE.Mesh(new THREE.TubeGeometry(path, 4 * points.length, 0.007, 8, false), basic(tr.color)));
    }
    const samples = new THREE.InstancedMesh(new THREE.SphereGeometry(0.009, 8, 6), basic(tr.color), points.length);
    points.forEach((p, i) => samples.setMatrixAt(i, new THREE.Matrix4().makeTranslation(p.x, p.y, p.z)));
    g.add(samples);
    tr.failing.forEach((f) => {
      const ball = new THREE.Mesh(new THREE.SphereGeometry(0.02, 16, 12), basic(C.failing));
      ball.position.set(f[1], f[2], f[3]);
      g.add(ball);
    });
    const zmpPoints = tr.zmp.filter((p) => p !== null).map(vec);
    const zmpGroup = group("zmp:" + tr.label);
    if (zmpPoints.length > 1) {
      zmpGroup.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(zmpPoints), new THREE.LineBasicMaterial({ color: C.zmp })));
    }
    const impulses = tr.pushes.map((p) => Math.hypot(p.impulse[0], p.impulse[1], p.impulse[2]));
    const biggest = Math.max(1e-9, ...impulses);
    tr.pushes.forEach((p, k) => {
      const direction = vec(p.impulse).normalize();
      const length = 0.1 + 0.2 * (impulses[k] / biggest);
      const from = vec(p.at).sub(direction.clone().multiplyScalar(length));
      g.add(new THREE.ArrowHelper(direction, from, length, C.push, 0.05, 0.03));
      labels.add(label(`push ${impulses[k].toFixed(1)} N·s at t = ${p.time.toFixed(2)} s`, from.clone(), C.push, 0.03));
    });
    if (tr.fall) {
      const at = vec(tr.fall.at);
      const cross = new THREE.Group();
      [Math.PI / 4, -Math.PI / 4].forEach((angle) => {
        const bar = new THREE.Mesh(new THREE.BoxGeometry(0.12, 0.02, 0.02), basic(C.fall));
        bar.rotation.y = angle;
        cross.add(bar);
      });
      cross.position.copy(at);
      g.add(cross);
      labels.add(label(`${tr.label}: FELL at t = ${tr.fall.time.toFixed(2)} s (${tr.fall.reason})`, at.clone().add(new THREE.Vector3(0.04, 0, 0.04)), C.fall, 0.035));
    }
    const marker = new THREE.Mesh(new THREE.SphereGeometry(0.03, 24, 16), basic(tr.marker));
    scene.add(marker);
    const zmpMarker = new THREE.Mesh(new THREE.CylinderGeometry(0.018, 0.018, 0.004, 24), basic(C.zmp));
    zmpMarker.rotation.x = Math.PI / 2;
    zmpGroup.add(zmpMarker);
    const drop = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]), new THREE.LineDashedMaterial({ color: C.zmp, dashSize: 0.02, gapSize: 0.015 }));
    zmpGroup.add(drop);
    return { data: tr, marker: marker, zmpMarker: zmpMarker, drop: drop, arrows: [] };
  });
  const forceGroup = group("forces");

  // ---- robot meshes (baloco view --whole-body) ----
  let robot = null;
  if (DATA.robot) {
    const decode = (text, Type) => {
      const bytes = Uint8Array.from(atob(text), (c) => c.charCodeAt(0));
      return new Type(bytes.buffer);
    };
    const g = group("robot");
    const poses = decode(DATA.robot.poses, Float32Array);
    const meshes = DATA.robot.meshes.map((m) => {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute("position", new THREE.BufferAttribute(decode(m.positions, Float32Array), 3));
      geometry.setIndex(new THREE.BufferAttribute(decode(m.indices, m.wide ? Uint32Array : Uint16Array), 1));
      geometry.computeVertexNormals();
      const mesh = new THREE.Mesh(geometry, new THREE.MeshLambertMaterial({ color: new THREE.Color(m.color[0], m.color[1], m.color[2]), transparent: m.color[3] < 1, opacity: m.color[3], side: THREE.DoubleSide }));
      g.add(mesh);
      return mesh;
    });
    robot = { data: DATA.robot, poses: poses, meshes: meshes };
  }

  // ---- time ----
  const slider = document.getElementById("baloco-time");
  const clock = document.getElementById("baloco-clock");
  slider.max = DATA.duration;
  slider.step = DATA.dt / 10;
  let now = 0;

  function rowAt(t, times, rows) {
    const i = Math.floor(t / (times[1] - times[0] || 1) + 1e-9);
    return Math.max(0, Math.min(rows - 1, i));
  }
  function comAt(tr, t) {
    const times = tr.t, last = times.length - 1;
    if (t <= times[0]) return vec(tr.com[0]);
    if (t >= times[last]) return vec(tr.com[last]);
    const i = rowAt(t, times, last);
    const s = (t - times[i]) / (times[i + 1] - times[i]);
    return vec(tr.com[i]).lerp(vec(tr.com[i + 1]), s);
  }

  function setTime(t) {
    now = Math.max(0, Math.min(DATA.duration, t));
    slider.value = now;
    clock.textContent = "t = " + now.toFixed(2) + " s";
    patches.forEach((p) => {
      const active = now >= p.support.start - 1e-9 && now < p.support.end - 1e-9;
      const last = p.support.end >= DATA.duration - 1e-9 && now >= DATA.duration - 1e-9;
      p.material.color.copy(active || last ? p.color : new THREE.Color(C.inactive));
    });
    forceGroup.clear();
    trajectories.forEach((tr) => {
      const com = comAt(tr.data, now);
      tr.marker.position.copy(com);
      const row = rowAt(now, tr.data.t, tr.data.forces.length);
      tr.data.forces[row].forEach((f) => {
        const force = new THREE.Vector3(f[3], f[4], f[5]);
        const length = force.length() * DATA.force_scale;
        if (length < 1e-4) return;
        forceGroup.add(new THREE.ArrowHelper(force.normalize(), new THREE.Vector3(f[0], f[1], f[2]), length, C.force, Math.min(0.04, 0.4 * length), Math.min(0.02, 0.2 * length)));
      });
      const zmp = tr.data.zmp[row];
      tr.zmpMarker.visible = tr.drop.visible = zmp !== null;
      if (zmp !== null) {
        tr.zmpMarker.position.copy(vec(zmp));
        tr.drop.geometry.setFromPoints([vec(tr.data.com[row]), vec(zmp)]);
        tr.drop.computeLineDistances();
      }
    });
    if (robot) {
      const frames = robot.data.t.length, n = robot.meshes.length;
      const frame = Math.max(0, Math.min(frames - 1, Math.round(now / (robot.data.t[1] - robot.data.t[0] || 1))));
      robot.meshes.forEach((mesh, k) => {
        const o = 7 * (frame * n + k), q = robot.poses;
        mesh.position.set(q[o], q[o + 1], q[o + 2]);
        mesh.quaternion.set(q[o + 3], q[o + 4], q[o + 5], q[o + 6]);
      });
    }
    render();
  }

  // ---- camera: orbit about a target, drag to turn, shift-drag or right-drag to pan, wheel to zoom ----
  const orbit = { target: new THREE.Vector3(), distance: 1, azimuth: -1.95, elevation: 0.42 }; // target and distance: frameScene
  let framed = true; // until the user turns, pans or zooms, a resize frames the scene again

  // what the default view shows: every support (with its block and backing), CoM path, failing sample, push,
  // fall and the robot in every pose, not the labels nor the forces of one time
  function sceneBox() {
    scene.updateMatrixWorld(true);
    const box = new THREE.Box3();
    [surfaces].concat(trajectories.map((tr) => groups["trajectory:" + tr.data.label])).forEach((g) => box.expandByObject(g));
    if (robot) {
      const frames = robot.data.t.length, n = robot.meshes.length, q = robot.poses, m = new THREE.Matrix4();
      robot.meshes.forEach((mesh, k) => {
        if (!mesh.geometry.boundingBox) mesh.geometry.computeBoundingBox();
        for (let frame = 0; frame < frames; frame++) {
          const o = 7 * (frame * n + k);
          m.compose(new THREE.Vector3(q[o], q[o + 1], q[o + 2]), new THREE.Quaternion(q[o + 3], q[o + 4], q[o + 5], q[o + 6]), new THREE.Vector3(1, 1, 1));
          box.union(mesh.geometry.boundingBox.clone().applyMatrix4(m));
        }
      });
    }
    if (box.isEmpty()) box.expandByPoint(new THREE.Vector3(0, 0, 0));
    return box;
  }
  const frameBox = sceneBox();
  const corners = [0, 1, 2, 3, 4, 5, 6, 7].map((k) => new THREE.Vector3(
    k & 1 ? frameBox.max.x : frameBox.min.x, k & 2 ? frameBox.max.y : frameBox.min.y, k & 4 ? frameBox.max.z : frameBox.min.z));
  const FRAME_MARGIN = 0.9; // of the half-width and half-height of the view the box's corners may reach

  function projected() {
    camera.updateMatrixWorld(true);
    return corners.map((c) => c.clone().project(camera));
  }
  function inView(points) {
    return points.every((p) => Math.abs(p.x) <= FRAME_MARGIN && Math.abs(p.y) <= FRAME_MARGIN && p.z > -1 && p.z < 1);
  }
  // the camera on its default direction, looking at the box's centre from the nearest distance at which every
  // corner of the box (so the whole box, a convex set) projects inside the view
  function frameScene() {
    const sphere = frameBox.getBoundingSphere(new THREE.Sphere());
    const radius = Math.max(sphere.radius, 0.05);
    const half = (Math.PI / 360) * camera.fov, wide = Math.atan(Math.tan(half) * camera.aspect);
    let far = radius / Math.sin(FRAME_MARGIN * Math.min(half, wide)) + radius, near = radius;
    orbit.target.copy(sphere.center);
    camera.far = far + 4 * radius;
    camera.updateProjectionMatrix();
    for (let k = 0; k < 40; k++) {
      orbit.distance = (near + far) / 2;
      placeCamera();
      if (inView(projected())) far = orbit.distance;
      else near = orbit.distance;
    }
    orbit.distance = far;
    placeCamera();
    document.body.dataset.frame = JSON.stringify({
      box: [frameBox.min.toArray(), frameBox.max.toArray()],
      corners: projected().map((p) => p.toArray()),
    });
  }
  function placeCamera() {
    const c = Math.cos(orbit.elevation);
    camera.position.set(
      orbit.target.x + orbit.distance * c * Math.cos(orbit.azimuth),
      orbit.target.y + orbit.distance * c * Math.sin(orbit.azimuth),
      orbit.target.z + orbit.distance * Math.sin(orbit.elevation)
    );
    camera.lookAt(orbit.target);
  }
  let drag = null;
  renderer.domElement.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
    framed = false;
    renderer.domElement.setPointerCapture(e.pointerId);
  });
  renderer.domElement.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) {
      const right = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 1);
      const k = orbit.distance / renderer.domElement.clientHeight;
      orbit.target.add(right.multiplyScalar(-dx * k)).add(up.multiplyScalar(dy * k));
    } else {
      orbit.azimuth -= dx * 0.008;
      orbit.elevation = Math.max(-1.5, Math.min(1.5, orbit.elevation + dy * 0.008));
    }
    placeCamera();
    render();
  });
  renderer.domElement.addEventListener("pointerup", () => (drag = null));
  renderer.domElement.addEventListener("contextmenu", (e) => e.preventDefault());
  renderer.domElement.addEventListener("wheel", (e) => {
    e.preventDefault();
    framed = false;
    orbit.distance *= Math.exp(e.deltaY * 0.001);
    placeCamera();
    render();
  }, { passive: false });

  // ---- controls ----
  const toggles = { cones: false, forces: true, zmp: true, labels: true, robot: true };
  Object.keys(toggles).forEach((key) => {
    if (params.has(key)) toggles[key] = params.get(key) === "1";
    const box = document.getElementById("baloco-" + key);
    if (!box) return;
    box.checked = toggles[key];
    box.addEventListener("change", () => {
      toggles[key] = box.checked;
      applyToggles();
      render();
    });
  });
  function applyToggles() {
    cones.visible = toggles.cones;
    forceGroup.visible = toggles.forces;
    labels.visible = toggles.labels;
    Object.keys(groups).forEach((name) => {
      if (name.startsWith("zmp:")) groups[name].visible = toggles.zmp;
    });
    if (groups.robot) groups.robot.visible = toggles.robot;
  }
  document.getElementById("baloco-robot-toggle").hidden = !DATA.robot;
  document.getElementById("baloco-info").hidden = params.get("info") === "0";

  let playing = false, last = null;
  const play = document.getElementById("baloco-play");
  function tick(stamp) {
    if (!playing) return;
    if (last !== null) {
      const next = now + (stamp - last) / 1000;
      setTime(next > DATA.duration ? 0 : next);
    }
    last = stamp;
    requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    playing = on;
    play.textContent = on ? "pause" : "play";
    last = null;
    if (on) requestAnimationFrame(tick);
  }
  play.addEventListener("click", () => setPlaying(!playing));
  slider.addEventListener("input", () => {
    setPlaying(false);
    setTime(parseFloat(slider.value));
  });
  window.addEventListener("keydown", (e) => {
    if (e.key === " ") { e.preventDefault(); setPlaying(!playing); }
    if (e.key === "ArrowRight") setTime(now + DATA.dt);
    if (e.key === "ArrowLeft") setTime(now - DATA.dt);
  });

  // ---- legend ----
  const legend = document.getElementById("baloco-legend");
  DATA.trajectories.forEach((tr) => {
    const line = document.createElement("div");
    const fell = tr.fall ? `, fell at ${tr.fall.time.toFixed(2)} s` : "";
    const pushed = tr.pushes.length ? `, ${tr.pushes.length} push${tr.pushes.length > 1 ? "es" : ""}` : "";
    line.innerHTML = `<span class="sw" style="background:${tr.color}"></span><span class="sw dot" style="background:${tr.marker}"></span>`;
    const task = tr.task === null ? "" : tr.task.done ? ", task done" : `, task NOT done (${tr.task.reasons.length} reason${tr.task.reasons.length === 1 ? "" : "s"})`;
    line.appendChild(document.createTextNode(`${tr.label}: ${tr.method}, ${tr.status.replace("_", " ")}${task}${pushed}${fell}` + (tr.failing.length ? `, ${tr.failing.length} failing samples (red)` : "")));
    legend.appendChild(line);
  });
  if (DATA.robot) {
    // the whole-body run's own verdict: a balanced CoM plan says nothing of whether the robot executed it
    const r = DATA.robot, line = document.createElement("div");
    line.id = "baloco-robot-verdict";
    const reasons = r.reasons.length ? `: ${r.reasons[0]}` + (r.reasons.length > 1 ? ` (+${r.reasons.length - 1} more)` : "") : "";
    if (r.verdict) line.textContent = r.verdict;  // a simulated run (baloco view --simulation): its own verdict
    else if (r.executable === true) line.textContent = `robot ${r.name} (whole body): executable`;
    else if (r.executable === false) line.textContent = `robot ${r.name} (whole body): NOT executable${reasons}`;
    else line.textContent = `robot ${r.name} (whole body): no verdict in the file`;
    if (r.verdict ? r.ok !== true : r.executable !== true) line.style.color = C.fall;
    legend.appendChild(line);
  }
  document.getElementById("baloco-scale").textContent =
    `force arrows: ${(0.1 / DATA.force_scale).toFixed(0)} N per 0.1 m (weight M|g| = ${DATA.weight.toFixed(0)} N)`;

  function resize() {
    const box = document.getElementById("baloco-canvas");
    renderer.setSize(box.clientWidth, box.clientHeight);
    camera.aspect = box.clientWidth / Math.max(1, box.clientHeight);
    camera.updateProjectionMatrix();
    if (framed) frameScene();
    render();
  }
  function render() {
    renderer.render(scene, camera);
  }
  window.addEventListener("resize", resize);

  applyToggles();
  resize();
  setTime(parseFloat(params.get("t") || "0"));
  if (params.get("play") === "1") setPlaying(true);
  document.body.dataset.labels = JSON.stringify(labelTexts);
  document.body.dataset.terrain = JSON.stringify(terrainState());
  document.body.dataset.ready = "1";
})();
