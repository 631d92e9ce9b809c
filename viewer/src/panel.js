// The side panel: legend, toggles, the clicked box's numbers, the objects and the camera images.
import { COLOURS, css } from './colours.js';

function element(tag, className, text) {
    const e = document.createElement(tag);
    if (className) e.className = className;
    if (text !== undefined) e.textContent = text;
    return e;
}

const fixed = (v, digits) => (typeof v === 'number' ? v.toFixed(digits) : 'n/a');

function boxLine(name, b) {
    if (!b) return `${name}: none`;
    return `${name}: x ${fixed(b.x, 2)} y ${fixed(b.y, 2)} z ${fixed(b.z, 2)} m\n` +
           `  w ${fixed(b.w, 2)} l ${fixed(b.l, 2)} h ${fixed(b.h, 2)} m, yaw ${fixed(b.yaw, 3)} rad`;
}

// The text shown for a clicked box: an object of the frame's proposals, or a ground-truth box
// that no proposal matched (`extra`).
export function describeObject(o, extra, kind) {
    if (!o) {
        return [`ground truth (no proposal): ${extra.class || extra.category || '?'}`,
                boxLine('truth', extra.box)].join('\n');
    }
    return [
        `${kind === 'truth' ? 'ground truth' : 'predicted'} box of object ${o.id}`,
        `class: ${o.class || '?'}   camera: ${o.camera}`,
        `score: ${fixed(o.score, 3)}   2D score: ${fixed(o.score_2d, 3)}`,
        `3D IoU: ${fixed(o.iou3d, 3)}   BEV IoU: ${fixed(o.iou_bev, 3)}`,
        `centre error: ${fixed(o.centre_error, 2)} m (BEV ${fixed(o.centre_error_bev, 2)} m)`,
        `points: ${o.cluster_points} in the cluster, ${o.frustum_points} in the frustum` +
            (o.fallback ? ' (fallback: no cluster)' : '') + (o.empty ? ' (empty frustum)' : ''),
        boxLine('truth', o.truth),
        boxLine('predicted', o.predicted),
    ].join('\n');
}

export function buildPanel(root, data, callbacks) {
    const panel = element('div', 'f3d-panel');
    root.appendChild(panel);
    panel.appendChild(element('h3', '', data.title || 'frustum3d'));
    const p = data.points;
    panel.appendChild(element('div', '', `${p.count} of ${p.total} LiDAR points shown` +
        (p.count < p.total ? ` (decimated above ${p.limit}; every frustum point kept)` : '')));
    const legend = element('div', 'f3d-legend');
    const swatches = [
        [COLOURS.truth, 'ground truth'], [COLOURS.predicted, 'predicted'],
        [COLOURS.wedge, 'frustum wedge'], [COLOURS.chosen, "the object's cluster"],
        [COLOURS.ground, 'frustum ground'], [COLOURS.selected, 'selected box'],
    ];
    for (const [colour, name] of swatches) {
        const row = element('div');
        const s = element('span');
        s.style.background = css(colour);
        row.append(s, name);
        legend.appendChild(row);
    }
    legend.appendChild(element('div', '', 'other points: by height (viridis), other clusters by label'));
    panel.appendChild(legend);
    const toggles = element('div', 'f3d-toggles');
    for (const [name, label, on] of [['truth', 'ground truth', true], ['predicted', 'predicted', true],
                                     ['wedges', 'frustum wedges', true], ['height', 'all points by height', false]]) {
        const l = element('label');
        const box = element('input');
        box.type = 'checkbox';
        box.checked = on;
        box.addEventListener('change', () => callbacks.onToggle(name, box.checked));
        l.append(box, ' ' + label);
        toggles.appendChild(l);
    }
    panel.appendChild(toggles);
    const reset = element('button', '', 'reset view');
    reset.addEventListener('click', () => callbacks.onReset());
    panel.appendChild(reset);
    panel.appendChild(element('div', '', 'drag: orbit, right-drag: pan, wheel: zoom; click a box'));
    panel.appendChild(element('h3', '', 'Selected box'));
    const info = element('div', 'f3d-info', 'click a box');
    info.id = 'frustum3d-info';
    panel.appendChild(info);
    if (data.objects.length) {
        panel.appendChild(element('h3', '', `Objects (${data.objects.length})`));
        const table = element('table', 'f3d-objects');
        data.objects.forEach((o, index) => {
            const row = element('tr');
            row.append(element('td', '', String(o.id)), element('td', '', o.class || '?'),
                       element('td', '', o.camera), element('td', '', 'IoU ' + fixed(o.iou3d, 2)));
            row.addEventListener('click', () => callbacks.onSelect(index));
            table.appendChild(row);
        });
        panel.appendChild(table);
    }
    for (const camera of data.cameras || []) {
        const figure = element('div', 'f3d-camera');
        figure.appendChild(element('div', '', camera.name));
        const img = element('img');
        img.alt = camera.name;
        img.src = camera.image;
        figure.appendChild(img);
        panel.appendChild(figure);
    }
    return {
        showInfo(text) {
            info.textContent = text || 'click a box';
        },
        infoText() {
            return info.textContent;
        },
    };
}
