// Box geometry in the LiDAR frame: {x, y, z} the centre, l along the heading (local x), w across
// it (local y), h up, yaw from +x towards +y.
import { Matrix4 } from 'three';

// The 8 corners: 0-3 the bottom face (front-left, rear-left, rear-right, front-right), 4-7 the
// top face above them, as Box3D::Corners.
export function boxCorners(b) {
    const c = Math.cos(b.yaw), s = Math.sin(b.yaw);
    const local = [[1, 1], [-1, 1], [-1, -1], [1, -1]];
    const corners = [];
    for (const dz of [-0.5, 0.5]) {
        for (const [fx, fy] of local) {
            const lx = 0.5 * b.l * fx, ly = 0.5 * b.w * fy;
            corners.push([b.x + c * lx - s * ly, b.y + s * lx + c * ly, b.z + dz * b.h]);
        }
    }
    return corners;
}

// Line-segment vertices: the 12 edges, a line from the centre to the front face's centre and the
// front face's diagonals (the heading mark).
export function boxEdges(b) {
    const k = boxCorners(b);
    const pairs = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4],
                   [0, 4], [1, 5], [2, 6], [3, 7], [0, 7], [3, 4]];
    const v = [];
    for (const [i, j] of pairs) v.push(...k[i], ...k[j]);
    const front = [b.x + 0.5 * b.l * Math.cos(b.yaw), b.y + 0.5 * b.l * Math.sin(b.yaw), b.z];
    v.push(b.x, b.y, b.z, ...front);
    return v;
}

// The matrix taking the unit cube [-0.5, 0.5]^3 onto the box.
export function boxMatrix(b) {
    const m = new Matrix4().makeRotationZ(b.yaw);
    m.scale({ x: Math.max(b.l, 1e-3), y: Math.max(b.w, 1e-3), z: Math.max(b.h, 1e-3) });
    m.setPosition(b.x, b.y, b.z);
    return m;
}
