// Colours (RGB in [0, 1]). Ground truth green and predictions red as in the report's pictures;
// the height scale (viridis) has neither, so the browser test can find the boxes by colour.
export const COLOURS = {
    background: [0.07, 0.07, 0.09],
    truth: [0.19, 1.0, 0.19],
    predicted: [1.0, 0.19, 0.19],
    selected: [1.0, 1.0, 0.3],
    wedge: [1.0, 0.68, 0.1],
    chosen: [1.0, 1.0, 1.0],
    ground: [0.45, 0.45, 0.45],
    noise: [0.28, 0.28, 0.3],
};

// Viridis at 9 stops.
const VIRIDIS = [
    [0.267, 0.005, 0.329], [0.283, 0.141, 0.458], [0.254, 0.265, 0.53], [0.207, 0.372, 0.553],
    [0.164, 0.471, 0.558], [0.128, 0.567, 0.551], [0.135, 0.659, 0.518], [0.267, 0.749, 0.441],
    [0.478, 0.821, 0.318], [0.741, 0.873, 0.15], [0.993, 0.906, 0.144],
];

export function heightColour(z, range) {
    const t = Math.min(1, Math.max(0, (z - range[0]) / (range[1] - range[0])));
    const f = t * (VIRIDIS.length - 1), i = Math.min(VIRIDIS.length - 2, Math.floor(f)), u = f - i;
    const a = VIRIDIS[i], b = VIRIDIS[i + 1];
    return [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]), a[2] + u * (b[2] - a[2])];
}

// A distinct colour per cluster id (golden-angle hues, never pure red or green).
export function clusterColour(id) {
    const hue = ((id * 137.508 + 200) % 360) / 360;
    const s = 0.55, l = 0.6;
    const f = (n) => {
        const k = (n + hue * 12) % 12;
        return l - s * Math.min(l, 1 - l) * Math.max(-1, Math.min(k - 3, 9 - k, 1));
    };
    return [f(0), f(8), f(4)];
}

export function css(c) {
    return `rgb(${c.map((v) => Math.round(255 * v)).join(',')})`;
}
