// The three.js scene of a replay: bodies built from MuJoCo-style primitive geoms, the tip frames
// {2} and {3}, the desired {3}, force arrows, labels. World frame z up, as MuJoCo.

import {
  AmbientLight,
  Box3,
  BoxGeometry,
  CapsuleGeometry,
  Color,
  ConeGeometry,
  CylinderGeometry,
  DirectionalLight,
  DoubleSide,
  BufferGeometry,
  Float32BufferAttribute,
  GridHelper,
  Group,
  HemisphereLight,
  Line,
  LineBasicMaterial,
  Mesh,
  MeshBasicMaterial,
  MeshStandardMaterial,
  PCFShadowMap,
  PerspectiveCamera,
  PlaneGeometry,
  Quaternion,
  Scene,
  SphereGeometry,
  SRGBColorSpace,
  Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { CSS2DObject, CSS2DRenderer } from 'three/examples/jsm/renderers/CSS2DRenderer.js';

export const BACKGROUND = '#f3f4f6';
const CONTACT_COLOR = '#22b14c';
const FT_COLOR = '#e0157a';
const OPERATOR_COLOR = '#00897b';
const COLLISION_COLOR = '#f2a900';
const UP = new Vector3(0, 1, 0);

function srgb(c) {
  // c: "#rrggbb" or [r, g, b(, a)] in [0, 1], both sRGB
  const col = new Color();
  if (Array.isArray(c)) col.setRGB(c[0], c[1], c[2], SRGBColorSpace);
  else col.set(c);
  return col;
}

// MuJoCo quaternion [w, x, y, z] -> three.js Quaternion
function quat(q, out = new Quaternion()) {
  return out.set(q[1], q[2], q[3], q[0]).normalize();
}

function geometryOf(g) {
  const s = g.size;
  switch (g.type) {
    case 'box':
      return new BoxGeometry(2 * s[0], 2 * s[1], 2 * s[2]);
    case 'sphere':
      return new SphereGeometry(s[0], 32, 20);
    case 'ellipsoid':
      return new SphereGeometry(1, 32, 20).scale(s[0], s[1], s[2]);
    case 'capsule':
      // MuJoCo: radius, half-length of the cylindrical part, along local z; three.js: along y
      return new CapsuleGeometry(s[0], 2 * s[1], 8, 24).rotateX(Math.PI / 2);
    case 'cylinder':
      return new CylinderGeometry(s[0], s[0], 2 * s[1], 32).rotateX(Math.PI / 2);
    case 'plane': {
      // MuJoCo: half-sizes in x and y (0: infinite), grid spacing; normal +z
      const hx = s[0] > 0 ? s[0] : 3;
      const hy = s[1] > 0 ? s[1] : 3;
      return new PlaneGeometry(2 * hx, 2 * hy);
    }
    default:
      return null;
  }
}

// An arrow made of a cylinder and a cone (three's ArrowHelper draws a 1-pixel line).
class Arrow {
  constructor(color, radius = 0.006) {
    this.object = new Group();
    // drawn over the geometry (a force at a sensor inside the tool would be hidden otherwise)
    const mat = new MeshBasicMaterial({ color: srgb(color), transparent: true, opacity: 0.9, depthTest: false, depthWrite: false });
    this.shaft = new Mesh(new CylinderGeometry(1, 1, 1, 16).translate(0, 0.5, 0), mat);
    this.head = new Mesh(new ConeGeometry(1, 1, 20).translate(0, -0.5, 0), mat);
    this.shaft.renderOrder = this.head.renderOrder = 9;
    this.radius = radius;
    this.object.add(this.shaft, this.head);
    this.object.visible = false;
    this._dir = new Vector3();
  }

  // Draws vector `v` (already scaled to metres) from `origin` (tail) or, with headAt, ending there.
  set(origin, v, headAt = false) {
    const len = v.length();
    if (!(len > 1e-4)) {
      this.object.visible = false;
      return;
    }
    this.object.visible = true;
    this._dir.copy(v).divideScalar(len);
    this.object.quaternion.setFromUnitVectors(UP, this._dir);
    this.object.position.copy(origin);
    if (headAt) this.object.position.addScaledVector(this._dir, -len);
    const headLen = Math.min(0.045, 0.4 * len);
    const r = this.radius;
    this.shaft.scale.set(r, len - headLen, r);
    this.head.scale.set(2.3 * r, headLen, 2.3 * r);
    this.head.position.set(0, len, 0);
  }
}

function makeTriad(length, opacity) {
  const g = new Group();
  const colors = ['#e53935', '#2e9d40', '#1e6fd9'];
  const r = length * 0.045;
  const rot = [
    new Quaternion().setFromUnitVectors(UP, new Vector3(1, 0, 0)),
    new Quaternion(),
    new Quaternion().setFromUnitVectors(UP, new Vector3(0, 0, 1)),
  ];
  for (let k = 0; k < 3; k++) {
    const mat = new MeshBasicMaterial({
      color: srgb(colors[k]),
      transparent: true,
      opacity,
      depthTest: false,
      depthWrite: false,
    });
    const axis = new Group();
    const shaft = new Mesh(new CylinderGeometry(r, r, length * 0.78, 12).translate(0, length * 0.39, 0), mat);
    const head = new Mesh(new ConeGeometry(r * 2.4, length * 0.22, 16).translate(0, length * 0.89, 0), mat);
    shaft.renderOrder = head.renderOrder = 10;
    axis.add(shaft, head);
    axis.quaternion.copy(rot[k]);
    g.add(axis);
  }
  return g;
}

function label(text, className, color) {
  const el = document.createElement('div');
  el.className = className;
  el.textContent = text;
  if (color) el.style.setProperty('--arm-color', color);
  return new CSS2DObject(el);
}

function cssColor(c) {
  return '#' + srgb(c).getHexString(SRGBColorSpace);
}

export class ReplayScene {
  constructor(container, model) {
    this.model = model;
    this.container = container;
    this._tmpQ = new Quaternion();
    this._tmpQ2 = new Quaternion();
    this._tmpV = new Vector3();
    this._tmpV2 = new Vector3();
    const renderer = new WebGLRenderer({ antialias: true });
    renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    renderer.shadowMap.enabled = true;
    renderer.shadowMap.type = PCFShadowMap;
    renderer.domElement.className = 'gl';
    container.appendChild(renderer.domElement);
    this.renderer = renderer;

    const labels = new CSS2DRenderer();
    labels.domElement.className = 'labels';
    container.appendChild(labels.domElement);
    this.labelRenderer = labels;

    const scene = new Scene();
    scene.background = srgb(BACKGROUND);
    this.scene = scene;

    const camera = new PerspectiveCamera(40, 1, 0.01, 100);
    camera.up.set(0, 0, 1);
    this.camera = camera;

    scene.add(new HemisphereLight(srgb('#ffffff'), srgb('#9a9486'), 1.6));
    scene.add(new AmbientLight(srgb('#ffffff'), 0.35));
    const sun = new DirectionalLight(srgb('#ffffff'), 2.2);
    sun.castShadow = true;
    sun.shadow.mapSize.set(2048, 2048);
    sun.shadow.bias = -0.0005;
    scene.add(sun, sun.target);
    this.sun = sun;

    this._buildBodies();
    this._buildOverlays();
    this._frameBounds();

    this.controls = new OrbitControls(camera, renderer.domElement);
    this.controls.target.copy(this.home.target);
    camera.position.copy(this.home.position);
    this.controls.update();
    this.controls.addEventListener('start', () => {
      this.userMoved = true;
    });
  }

  _buildBodies() {
    const model = this.model;
    const armColor = {
      A: srgb(model.arms.A ? model.arms.A.color : '#6f86a6'),
      B: srgb(model.arms.B ? model.arms.B.color : '#e8833a'),
    };
    this.bodyObjects = [];
    this.toolMaterials = [];
    this.armObjects = { A: [], B: [] };
    const world = new Group();
    world.name = 'world';
    this.scene.add(world);
    this.world = world;
    for (const b of model.bodies) {
      const obj = new Group();
      obj.name = b.name;
      if (b.pose) {
        obj.position.set(b.pose[0], b.pose[1], b.pose[2]);
        quat(b.pose.slice(3), obj.quaternion);
      }
      b.geoms.forEach((g) => {
        const geo = geometryOf(g);
        if (!geo) return;
        const own = !b.arm || g.role === 'tool' || g.role === 'own_color';
        const color = own ? srgb(g.rgba) : armColor[b.arm].clone();
        const alpha = g.rgba[3];
        const mat = new MeshStandardMaterial({
          color,
          roughness: g.type === 'plane' ? 0.95 : 0.55,
          metalness: g.type === 'plane' ? 0.0 : 0.15,
          transparent: alpha < 1,
          opacity: alpha,
        });
        if (g.type === 'plane') mat.side = DoubleSide;
        const mesh = new Mesh(geo, mat);
        mesh.position.set(g.pos[0], g.pos[1], g.pos[2]);
        quat(g.quat, mesh.quaternion);
        mesh.castShadow = g.type !== 'plane';
        mesh.receiveShadow = true;
        mesh.userData.isPlane = g.type === 'plane';
        mesh.userData.isGeom = true;
        if (g.role === 'tool') {
          mat.userData.baseColor = color.clone();
          this.toolMaterials.push(mat);
        }
        obj.add(mesh);
      });
      world.add(obj);
      this.bodyObjects.push(obj);
      if (b.arm) this.armObjects[b.arm].push(obj);
    }
    // a floor grid, 0.25 m cells, at z = 0 (above a MuJoCo plane there, if any)
    const grid = new GridHelper(6, 24, srgb('#b9bec7'), srgb('#d5d9df'));
    grid.rotation.x = Math.PI / 2;
    grid.position.z = 0.001;
    grid.userData.isPlane = true;
    world.add(grid);
  }

  _buildOverlays() {
    const m = this.model;
    const ov = m.overlays;
    const triadLen = 0.09;
    this.tips = {};
    this.armLabels = {};
    for (const key of ['A', 'B']) {
      const arm = m.arms[key];
      if (!arm) continue;
      const tip = new Group();
      tip.name = `${key}_tip`;
      tip.position.set(arm.tip.pos[0], arm.tip.pos[1], arm.tip.pos[2]);
      quat(arm.tip.quat, tip.quaternion);
      this.bodyObjects[arm.tip.body.index].add(tip);
      this.tips[key] = tip;
      const triad = makeTriad(triadLen, 0.95);
      tip.add(triad);
      const fl = label(key === 'A' ? '{2}' : '{3}', 'frame-label');
      fl.position.set(0, 0, triadLen * 1.15);
      tip.add(fl);
      this.overlayGroupFor('frames', triad, fl);
      if (arm.base) {
        // beside the base, away from the other arm's base (placed in setTime)
        const lab = label(arm.label, 'arm-label', cssColor(arm.color));
        lab.center.set(0.5, 1.0);
        this.scene.add(lab);
        this.armLabels[key] = lab;
        this.overlayGroupFor('labels', lab);
      }
    }
    // the desired {3}: pose relative to {2}, drawn as a ghost triad beside the actual {3}
    if (ov.frame3_desired_rel && this.tips.A) {
      const ghost = new Group();
      ghost.name = 'B_tip_desired';
      const triad = makeTriad(triadLen, 0.38);
      ghost.add(triad);
      this.tips.A.add(ghost);
      this.desired = ghost;
      this.overlayGroupFor('frames', ghost);
      // error line: actual {3} -> desired {3}
      const lg = new BufferGeometry();
      lg.setAttribute('position', new Float32BufferAttribute(new Float32Array(6), 3));
      this.errorLine = new Line(lg, new LineBasicMaterial({ color: srgb('#444444'), depthTest: false, transparent: true, opacity: 0.8 }));
      this.errorLine.renderOrder = 11;
      this.errorLine.frustumCulled = false;
      this.scene.add(this.errorLine);
      this.overlayGroupFor('frames', this.errorLine);
    }
    // relative position {2} -> {3}
    if (this.tips.A && this.tips.B) {
      const lg = new BufferGeometry();
      lg.setAttribute('position', new Float32BufferAttribute(new Float32Array(6), 3));
      this.relLine = new Line(lg, new LineBasicMaterial({ color: srgb('#7a7f88'), depthTest: false, transparent: true, opacity: 0.6 }));
      this.relLine.renderOrder = 11;
      this.relLine.frustumCulled = false;
      this.scene.add(this.relLine);
      this.overlayGroupFor('frames', this.relLine);
    }
    this.arrows = {};
    const addArrow = (name, color, r) => {
      if (!ov[name]) return;
      const a = new Arrow(color, r);
      this.scene.add(a.object);
      this.arrows[name] = a;
      this.overlayGroupFor('forces', a.object);
    };
    addArrow('ft', FT_COLOR, 0.0065);
    addArrow('operator', OPERATOR_COLOR, 0.0075);
    addArrow('collision', COLLISION_COLOR, 0.0075);
  }

  overlayGroupFor(group, ...objs) {
    if (!this.groups) this.groups = { frames: [], forces: [], labels: [] };
    this.groups[group].push(...objs);
  }

  setGroupVisible(group, visible) {
    this.groupHidden = this.groupHidden || {};
    this.groupHidden[group] = !visible;
    for (const o of this.groups[group] || []) {
      if (o.isCSS2DObject) o.element.style.visibility = visible ? '' : 'hidden';
      o.userData.groupHidden = !visible;
      // arrows also hide themselves for zero force; the update pass combines both
      if (group !== 'forces') o.visible = visible;
    }
  }

  setArmVisible(key, visible) {
    for (const o of this.armObjects[key] || []) {
      for (const c of o.children) if (c.isMesh) c.visible = visible;
    }
  }

  _frameBounds() {
    // pose everything at the first frame, then aim the camera at the robot
    this.setTime(0, 0);
    this.scene.updateMatrixWorld(true);
    // aim at the arms (all non-plane geometry if no body belongs to an arm)
    // (the corners of each geom's bounding box, in the world)
    const pointsOf = (armsOnly) => {
      const pts = [];
      this.model.bodies.forEach((b, bi) => {
        if (armsOnly && !b.arm) return;
        for (const c of this.bodyObjects[bi].children) {
          if (!c.isMesh || c.userData.isPlane || !c.userData.isGeom) continue;
          c.geometry.computeBoundingBox();
          const bb = c.geometry.boundingBox;
          for (let k = 0; k < 8; k++) {
            pts.push(new Vector3(k & 1 ? bb.max.x : bb.min.x, k & 2 ? bb.max.y : bb.min.y, k & 4 ? bb.max.z : bb.min.z).applyMatrix4(c.matrixWorld));
          }
        }
      });
      return pts;
    };
    let pts = pointsOf(true);
    if (!pts.length) pts = pointsOf(false);
    if (!pts.length) pts = [new Vector3(-1, -1, 0), new Vector3(1, 1, 1.5)];
    this.framePoints = pts;
    const box = new Box3().setFromPoints(pts);
    const center = box.getCenter(new Vector3());
    const radius = Math.max(0.25, 0.4 * box.getSize(new Vector3()).length());
    this.frameRadius = radius;
    const cam = this.model.data.camera;
    // from the front (+x), a little to B's side (-y) and above, as the MuJoCo renders
    this.home = { target: center.clone(), dir: new Vector3(1.0, -0.3, 0.45).normalize(), position: null, fixed: false };
    const size = 2 * radius;
    if (cam && Array.isArray(cam.target) && cam.target.length === 3) this.home.target.fromArray(cam.target);
    if (cam && Array.isArray(cam.position) && cam.position.length === 3) {
      this.home.position = new Vector3().fromArray(cam.position);
      this.home.dir.subVectors(this.home.position, this.home.target).normalize();
      this.home.fixed = true;
    }
    this._fitHome(1.6);
    const d = Math.max(2, size * 1.5);
    const s = this.sun;
    s.position.copy(center).add(new Vector3(0.6, -0.4, 1.6).multiplyScalar(d));
    s.target.position.copy(center);
    s.shadow.camera.left = s.shadow.camera.bottom = -d;
    s.shadow.camera.right = s.shadow.camera.top = d;
    s.shadow.camera.near = 0.1;
    s.shadow.camera.far = 5 * d;
    s.shadow.camera.updateProjectionMatrix();
  }

  // home camera distance: the arms' bounding sphere fills the narrower field of view
  _fitHome(aspect) {
    if (this.home.fixed) return;
    const tv = Math.tan((this.camera.fov * Math.PI) / 360);
    const th = tv * aspect;
    const dir = this.home.dir;
    const right = new Vector3().crossVectors(dir, this.camera.up).normalize().negate();
    const up = new Vector3().crossVectors(right, dir).normalize().negate();
    let dist = 0.5;
    const c = new Vector3();
    for (const p of this.framePoints) {
      c.subVectors(p, this.home.target);
      const depth = c.dot(dir); // towards the camera
      dist = Math.max(dist, depth + Math.abs(c.dot(right)) / th, depth + Math.abs(c.dot(up)) / tv);
    }
    this.home.position = this.home.target.clone().addScaledVector(dir, dist * 1.08);
  }

  resetView() {
    this.controls.target.copy(this.home.target);
    this.camera.position.copy(this.home.position);
    this.controls.update();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h);
    this.labelRenderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (!this.userMoved) {
      this._fitHome(w / h);
      this.resetView();
    }
  }

  // Pose of the scene between frames i and i + 1 (weight a): positions and forces linearly
  // interpolated, orientations by slerp, contact from frame i.
  setTime(i, a) {
    const m = this.model;
    const N = m.N;
    const j = a > 0 && i + 1 < N ? i + 1 : i;
    const poses = m.data.frames.poses;
    const stride = m.movingCount * 7;
    const q0 = this._tmpQ;
    const q1 = this._tmpQ2;
    for (const b of m.bodies) {
      if (b.moving < 0) continue;
      const obj = this.bodyObjects[b.index];
      const o0 = i * stride + b.moving * 7;
      const o1 = j * stride + b.moving * 7;
      obj.position.set(
        poses[o0] + a * (poses[o1] - poses[o0]),
        poses[o0 + 1] + a * (poses[o1 + 1] - poses[o0 + 1]),
        poses[o0 + 2] + a * (poses[o1 + 2] - poses[o0 + 2]),
      );
      q0.set(poses[o0 + 4], poses[o0 + 5], poses[o0 + 6], poses[o0 + 3]).normalize();
      if (j !== i) {
        q1.set(poses[o1 + 4], poses[o1 + 5], poses[o1 + 6], poses[o1 + 3]).normalize();
        obj.quaternion.slerpQuaternions(q0, q1, a);
      } else obj.quaternion.copy(q0);
    }
    const ov = m.overlays;
    if (this.desired && ov.frame3_desired_rel) {
      const d = ov.frame3_desired_rel;
      const o0 = i * 7;
      const o1 = j * 7;
      this.desired.position.set(d[o0] + a * (d[o1] - d[o0]), d[o0 + 1] + a * (d[o1 + 1] - d[o0 + 1]), d[o0 + 2] + a * (d[o1 + 2] - d[o0 + 2]));
      q0.set(d[o0 + 4], d[o0 + 5], d[o0 + 6], d[o0 + 3]).normalize();
      q1.set(d[o1 + 4], d[o1 + 5], d[o1 + 6], d[o1 + 3]).normalize();
      this.desired.quaternion.slerpQuaternions(q0, q1, a);
    }
    const lerp6 = (arr, out, outV) => {
      const o0 = i * 6;
      const o1 = j * 6;
      out.set(arr[o0] + a * (arr[o1] - arr[o0]), arr[o0 + 1] + a * (arr[o1 + 1] - arr[o0 + 1]), arr[o0 + 2] + a * (arr[o1 + 2] - arr[o0 + 2]));
      outV.set(arr[o0 + 3] + a * (arr[o1 + 3] - arr[o0 + 3]), arr[o0 + 4] + a * (arr[o1 + 4] - arr[o0 + 4]), arr[o0 + 5] + a * (arr[o1 + 5] - arr[o0 + 5]));
    };
    this.forces = {};
    const p = new Vector3();
    const f = new Vector3();
    for (const name of ['ft', 'operator', 'collision']) {
      const arrow = this.arrows && this.arrows[name];
      if (!arrow) continue;
      lerp6(ov[name], p, f);
      this.forces[name] = f.length();
      arrow.set(p, f.clone().multiplyScalar(ov.force_scale), true);
      if (arrow.object.userData.groupHidden) arrow.object.visible = false;
    }
    this._placeLabels();
    this.contact = ov.contact ? ov.contact[i] >= 0.5 : null;
    for (const mat of this.toolMaterials || []) {
      mat.color.copy(this.contact ? srgb(CONTACT_COLOR) : mat.userData.baseColor);
    }
  }

  _placeLabels() {
    const m = this.model;
    const bases = {};
    for (const key of ['A', 'B']) {
      if (m.arms[key] && m.arms[key].base) bases[key] = this.bodyObjects[m.arms[key].base.index].position;
    }
    for (const key of Object.keys(this.armLabels)) {
      const lab = this.armLabels[key];
      const other = bases[key === 'A' ? 'B' : 'A'];
      const out = this._tmpV.set(0, 0, 0);
      if (other) out.subVectors(bases[key], other).setZ(0);
      if (out.lengthSq() < 1e-8) out.set(0, 0, 0);
      else out.normalize().multiplyScalar(0.22);
      lab.position.copy(bases[key]).add(out).add(new Vector3(0, 0, 0.12));
    }
  }

  _updateLines() {
    const setLine = (line, a, b) => {
      const pos = line.geometry.attributes.position;
      pos.setXYZ(0, a.x, a.y, a.z);
      pos.setXYZ(1, b.x, b.y, b.z);
      pos.needsUpdate = true;
    };
    if (this.relLine || this.errorLine) {
      this.scene.updateMatrixWorld();
      const p2 = this.tips.A ? this.tips.A.getWorldPosition(this._tmpV) : null;
      const p3 = this.tips.B ? this.tips.B.getWorldPosition(this._tmpV2) : null;
      if (this.relLine) setLine(this.relLine, p2, p3);
      if (this.errorLine && p3) setLine(this.errorLine, p3, this.desired.getWorldPosition(new Vector3()));
    }
  }

  render() {
    this._updateLines();
    this.renderer.render(this.scene, this.camera);
    this.labelRenderer.render(this.scene, this.camera);
  }

  // world position of an object as drawn (from its matrixWorld after the last render)
  static worldPos(obj) {
    const e = obj.matrixWorld.elements;
    return [e[12], e[13], e[14]];
  }

  // world point -> CSS pixel position in the page's viewport
  project(p) {
    const v = new Vector3(p[0], p[1], p[2]).project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return {
      x: rect.left + ((v.x + 1) / 2) * rect.width,
      y: rect.top + ((1 - v.y) / 2) * rect.height,
      inside: v.z > -1 && v.z < 1 && Math.abs(v.x) <= 1 && Math.abs(v.y) <= 1,
    };
  }
}
