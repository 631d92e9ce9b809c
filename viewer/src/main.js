// The frustum3d 3D viewer: one frame's LiDAR points, ground-truth and predicted boxes, frustum
// wedges and camera images, from the JSON scene that `frustum3d view` (or the report) embeds in
// <script type="application/json" id="frustum3d-scene">. Everything is in this page: no request
// leaves it. Frames: the LiDAR frame, z up; boxes are {x, y, z, w, l, h, yaw} with l along the
// heading (docs/ARCHITECTURE.md).

import {
    BufferGeometry,
    Color,
    Float32BufferAttribute,
    LineBasicMaterial,
    LineSegments,
    PerspectiveCamera,
    Points,
    PointsMaterial,
    Raycaster,
    Scene,
    Vector2,
    Vector3,
    WebGLRenderer,
    Box3,
    ColorManagement,
    LinearSRGBColorSpace,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { heightColour, clusterColour, COLOURS } from './colours.js';
import { boxEdges, boxMatrix } from './boxes.js';
import { buildPanel, describeObject } from './panel.js';
import { STYLE } from './style.js';

function decodeBase64(text) {
    const binary = atob(text);
    const bytes = new Uint8Array(binary.length);
    for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
    return bytes.buffer;
}

// The points' colours: by height outside the frustums (or everywhere when byHeight), by cluster
// inside them (the chosen clusters white, ground grey, noise dark grey).
function pointColours(positions, clusters, chosen, byHeight, range) {
    const n = positions.length / 3;
    const colours = new Float32Array(3 * n);
    for (let i = 0; i < n; ++i) {
        const code = clusters[i];
        let c;
        if (byHeight || code === -1) c = heightColour(positions[3 * i + 2], range);
        else if (code === -2) c = COLOURS.ground;
        else if (code === -3) c = COLOURS.noise;
        else if (chosen.has(code)) c = COLOURS.chosen;
        else c = clusterColour(code);
        colours[3 * i] = c[0];
        colours[3 * i + 1] = c[1];
        colours[3 * i + 2] = c[2];
    }
    return colours;
}

// The 2nd and 98th percentile of z, so one far outlier does not flatten the colour scale.
function heightRange(positions) {
    const n = positions.length / 3;
    if (n === 0) return [0, 1];
    const step = Math.max(1, Math.floor(n / 20000));
    const z = [];
    for (let i = 0; i < n; i += step) z.push(positions[3 * i + 2]);
    z.sort((a, b) => a - b);
    const lo = z[Math.floor(0.02 * (z.length - 1))], hi = z[Math.floor(0.98 * (z.length - 1))];
    return hi > lo ? [lo, hi] : [lo, lo + 1];
}

function lines(vertices, colour, opacity = 1) {
    const geometry = new BufferGeometry();
    geometry.setAttribute('position', new Float32BufferAttribute(vertices, 3));
    const material = new LineBasicMaterial({ color: new Color(...colour) });
    if (opacity < 1) Object.assign(material, { transparent: true, opacity, depthWrite: false });
    return new LineSegments(geometry, material);
}

// A frustum wedge: [origin, far corner 0..3]; the four rays and the far rectangle.
function wedgeVertices(wedge) {
    const v = [];
    const [o, ...far] = wedge;
    for (let k = 0; k < 4; ++k) v.push(...o, ...far[k]);
    for (let k = 0; k < 4; ++k) v.push(...far[k], ...far[(k + 1) % 4]);
    return v;
}

class Viewer {
    constructor(root, data) {
        this.root = root;
        this.data = data;
        root.classList.add('f3d-root');
        const style = document.createElement('style');
        style.textContent = STYLE;
        root.appendChild(style);
        this.view = document.createElement('div');
        this.view.className = 'f3d-view';
        root.appendChild(this.view);
        this.errors = [];
        this.scene = new Scene();
        this.scene.background = new Color(...COLOURS.background);
        this.camera = new PerspectiveCamera(60, 1, 0.1, 2000);
        this.camera.up.set(0, 0, 1);
        this.renderer = new WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
        this.renderer.setPixelRatio(1);
        this.renderer.outputColorSpace = LinearSRGBColorSpace;
        this.view.appendChild(this.renderer.domElement);
        this.controls = new OrbitControls(this.camera, this.renderer.domElement);
        this.controls.addEventListener('change', () => this.render());
        this.addPoints();
        this.addBoxes();
        this.panel = buildPanel(root, data, {
            onToggle: (name, on) => this.toggle(name, on),
            onSelect: (index) => this.select(index),
            onReset: () => {
                this.homePose();
                this.render();
            },
        });
        this.homePose();
        this.installPicking();
        new ResizeObserver(() => this.resize()).observe(this.view);
        this.resize();
    }

    addPoints() {
        const p = this.data.points;
        this.positions = new Float32Array(decodeBase64(p.positions));
        this.clusters = new Int16Array(decodeBase64(p.clusters));
        this.chosen = new Set(this.data.objects.map((o) => o.cluster).filter((c) => c >= 0));
        this.range = heightRange(this.positions);
        const geometry = new BufferGeometry();
        geometry.setAttribute('position', new Float32BufferAttribute(this.positions, 3));
        geometry.setAttribute(
            'color',
            new Float32BufferAttribute(
                pointColours(this.positions, this.clusters, this.chosen, false, this.range), 3),
        );
        this.points = new Points(
            geometry, new PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true }));
        this.scene.add(this.points);
    }

    // Boxes as line boxes with a heading mark; an entry per box for picking.
    addBoxes() {
        this.boxes = [];
        this.groups = { truth: [], predicted: [], wedges: [] };
        const add = (box, kind, object) => {
            const mesh = lines(boxEdges(box), kind === 'truth' ? COLOURS.truth : COLOURS.predicted);
            this.scene.add(mesh);
            this.groups[kind].push(mesh);
            const inverse = boxMatrix(box).invert();
            this.boxes.push({ box, kind, object, mesh, inverse });
        };
        this.data.objects.forEach((o, index) => {
            if (o.truth) add(o.truth, 'truth', index);
            if (o.predicted) add(o.predicted, 'predicted', index);
            if (o.wedge) {
                const wedge = lines(wedgeVertices(o.wedge), COLOURS.wedge, 0.45);
                this.scene.add(wedge);
                this.groups.wedges.push(wedge);
            }
        });
        (this.data.ground_truth || []).forEach((g, index) => add(g.box, 'truth', -1 - index));
    }

    toggle(name, on) {
        if (name === 'height') {
            this.points.geometry.setAttribute(
                'color',
                new Float32BufferAttribute(
                    pointColours(this.positions, this.clusters, this.chosen, on, this.range), 3),
            );
        } else {
            for (const mesh of this.groups[name]) mesh.visible = on;
        }
        this.render();
    }

    // Behind and above the LiDAR, looking the way the vehicle drives (the scene's "forward").
    homePose() {
        const [fx, fy] = this.data.forward || [1, 0];
        this.camera.up.set(0, 0, 1);
        this.camera.position.set(-18 * fx, -18 * fy, 14);
        this.controls.target.set(12 * fx, 12 * fy, 0);
        this.controls.update();
    }

    resize() {
        const width = Math.max(1, this.view.clientWidth), height = Math.max(1, this.view.clientHeight);
        this.renderer.setSize(width, height, false);
        this.renderer.domElement.style.width = width + 'px';
        this.renderer.domElement.style.height = height + 'px';
        this.camera.aspect = width / height;
        this.camera.updateProjectionMatrix();
        this.render();
    }

    render() {
        this.renderer.render(this.scene, this.camera);
    }

    // The nearest box the ray through a canvas pixel enters (its index in this.boxes), or -1.
    pick(x, y) {
        const canvas = this.renderer.domElement;
        const ndc = new Vector2((2 * x) / canvas.clientWidth - 1, 1 - (2 * y) / canvas.clientHeight);
        const raycaster = new Raycaster();
        raycaster.setFromCamera(ndc, this.camera);
        const unit = new Box3(new Vector3(-0.5, -0.5, -0.5), new Vector3(0.5, 0.5, 0.5));
        let best = -1, bestDistance = Infinity;
        const hit = new Vector3();
        this.boxes.forEach((b, index) => {
            if (!b.mesh.visible) return;
            const ray = raycaster.ray.clone().applyMatrix4(b.inverse);
            if (!ray.intersectBox(unit, hit)) return;
            const world = hit.clone().applyMatrix4(boxMatrix(b.box));
            const distance = world.distanceTo(raycaster.ray.origin);
            if (distance < bestDistance) {
                bestDistance = distance;
                best = index;
            }
        });
        return best;
    }

    installPicking() {
        const canvas = this.renderer.domElement;
        let down = null;
        canvas.addEventListener('pointerdown', (e) => (down = [e.clientX, e.clientY]));
        canvas.addEventListener('click', (e) => {
            if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;  // a drag
            down = null;
            const rect = canvas.getBoundingClientRect();
            const index = this.pick(e.clientX - rect.left, e.clientY - rect.top);
            if (index >= 0) this.selectBox(index);
            else this.panel.showInfo(null);
        });
    }

    select(objectIndex) {
        const index = this.boxes.findIndex((b) => b.object === objectIndex && b.kind === 'predicted');
        const fallback = this.boxes.findIndex((b) => b.object === objectIndex);
        if (index >= 0 || fallback >= 0) this.selectBox(index >= 0 ? index : fallback);
    }

    selectBox(index) {
        for (const b of this.boxes) {
            b.mesh.material.color.setRGB(...(b.kind === 'truth' ? COLOURS.truth : COLOURS.predicted));
        }
        const b = this.boxes[index];
        b.mesh.material.color.setRGB(...COLOURS.selected);
        this.selected = index;
        const object = b.object >= 0 ? this.data.objects[b.object] : null;
        const extra = b.object < 0 ? this.data.ground_truth[-1 - b.object] : null;
        this.panel.showInfo(describeObject(object, extra, b.kind));
        this.render();
    }

    // The canvas pixel of a LiDAR-frame point under the current camera.
    project(x, y, z) {
        const v = new Vector3(x, y, z).project(this.camera);
        const canvas = this.renderer.domElement;
        return [((v.x + 1) / 2) * canvas.clientWidth, ((1 - v.y) / 2) * canvas.clientHeight];
    }
}

// The browser test's hook (tests/test_viewer.cpp): a fixed pose, the pixels, a click.
function installTestHook(viewer) {
    const hook = {
        // Straight down from `height` m above (cx, cy), LiDAR +x up on the screen, 60 deg
        // vertical field of view, the canvas `width` x `heightPx` px at the page's top-left.
        fixedPose(cx, cy, height, width, heightPx) {
            viewer.root.classList.add('f3d-test');
            viewer.view.style.width = width + 'px';
            viewer.view.style.height = heightPx + 'px';
            viewer.controls.target.set(cx, cy, 0);  // the controls stay on: a real click meets them
            viewer.camera.fov = 60;
            viewer.camera.up.set(1, 0, 0);
            viewer.camera.position.set(cx, cy, height);
            viewer.camera.lookAt(cx, cy, 0);
            viewer.camera.updateMatrixWorld();
            viewer.resize();  // the canvas size and aspect, then a render
        },
        // Pixels that differ from the background colour, from the drawing buffer.
        nonBackgroundPixels() {
            const gl = viewer.renderer.getContext();
            const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
            const pixels = new Uint8Array(4 * w * h);
            viewer.render();
            gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
            const bg = COLOURS.background.map((c) => Math.round(255 * c));
            let n = 0;
            for (let i = 0; i < w * h; ++i) {
                const d = Math.abs(pixels[4 * i] - bg[0]) + Math.abs(pixels[4 * i + 1] - bg[1]) +
                          Math.abs(pixels[4 * i + 2] - bg[2]);
                if (d > 30) ++n;
            }
            return { width: w, height: h, nonBackground: n };
        },
        // Clicks (a synthetic click event) at the projected centre of object i's predicted box.
        clickObject(i) {
            const o = viewer.data.objects[i];
            const box = o.predicted || o.truth;
            const [x, y] = viewer.project(box.x, box.y, box.z);
            const rect = viewer.renderer.domElement.getBoundingClientRect();
            viewer.renderer.domElement.dispatchEvent(new MouseEvent('click', {
                clientX: rect.left + x, clientY: rect.top + y, bubbles: true }));
            return { x, y, info: viewer.panel.infoText() };
        },
        resources() {
            return performance.getEntriesByType('resource').map((e) => e.name);
        },
        errors: viewer.errors,
    };
    window.__frustum3dTest = hook;
    return hook;
}

// The fixed pose of a location hash "#name=cx,cy,height,width,heightPx" (default 0,0,60,800,600).
function poseOf(hash) {
    const args = hash.split('=')[1];
    return args ? args.split(',').map(Number) : [0, 0, 60, 800, 600];
}

// #frustum3d-selftest=...: the fixed pose, the pixels, a click on the first box, the resources
// fetched; the verdict goes into <pre id="frustum3d-test-result"> for `chromium --dump-dom`.
// #frustum3d-pose=...: only the fixed pose (for `chromium --screenshot`).
function selfTest(hook, viewer, hash) {
    const pose = poseOf(hash);
    hook.fixedPose(...pose);
    if (hash.startsWith('#frustum3d-pose')) return;
    const verdict = { webgl: true, pixels: hook.nonBackgroundPixels() };
    const target = viewer.data.objects.findIndex((o) => o.predicted || o.truth);
    if (target >= 0) verdict.click = Object.assign({ object: target }, hook.clickObject(target));
    verdict.resources = hook.resources();
    verdict.errors = viewer.errors;
    const pre = document.createElement('pre');
    pre.id = 'frustum3d-test-result';
    pre.textContent = JSON.stringify(verdict);
    document.body.appendChild(pre);
}

function main() {
    ColorManagement.enabled = false;  // colours are shown as given
    const root = document.getElementById('frustum3d-viewer');
    const source = document.getElementById('frustum3d-scene');
    if (!root || !source) return;
    const errors = [];
    window.addEventListener('error', (e) => errors.push(String(e.message)));
    try {
        const viewer = new Viewer(root, JSON.parse(source.textContent));
        viewer.errors = errors;
        const hook = installTestHook(viewer);
        if (/^#frustum3d-(selftest|pose)/.test(location.hash)) selfTest(hook, viewer, location.hash);
    } catch (e) {
        root.textContent = '3D view unavailable: ' + e.message;
        const pre = document.createElement('pre');
        pre.id = 'frustum3d-test-result';
        pre.textContent = JSON.stringify({ webgl: false, error: String(e.message) });
        document.body.appendChild(pre);
    }
}

main();
