// node [--experimental-websocket] click.js CHROMIUM PROFILE URL X Y: opens URL in headless Chromium
// (software WebGL, every host name unresolvable), presses and releases the left mouse button at
// page pixel (X, Y) through the DevTools protocol (real input events, so the viewer's orbit
// controls see them too), prints {"info": the text of #frustum3d-info} and closes the browser.
// Used by tests/test_viewer.cpp (Viewer.ClickInHeadlessChromium); needs Node's WebSocket (20.10+).
const { spawn } = require('child_process');
const [chromium, profile, url, x, y] = process.argv.slice(2);
const browser = spawn(chromium, ['--headless', '--no-sandbox', '--use-angle=swiftshader',
    '--enable-unsafe-swiftshader', '--hide-scrollbars', '--host-resolver-rules=MAP * ~NOTFOUND',
    '--window-size=1200,700', '--remote-debugging-port=0', '--user-data-dir=' + profile, 'about:blank']);
let done = false, exited = false;
// Prints the result, stops the browser and exits once it has (at most 5 s later).
const finish = (code, out) => {
    if (done) return;
    done = true;
    if (out) console.log(JSON.stringify(out));
    if (exited) process.exit(code);
    browser.on('exit', () => process.exit(code));
    browser.kill();
    setTimeout(() => process.exit(code), 5000);
};
setTimeout(() => finish(2, { error: 'timeout' }), 60000);
let stderr = '';
browser.stderr.on('data', async (chunk) => {
    stderr += chunk;
    const m = stderr.match(/DevTools listening on (ws:\/\/\S+)/);
    if (!m || browser.started) return;
    browser.started = true;
    const port = new URL(m[1]).port;
    const targets = await (await fetch(`http://127.0.0.1:${port}/json/list`)).json();
    const page = targets.find((t) => t.type === 'page');
    const ws = new WebSocket(page.webSocketDebuggerUrl);
    let id = 0;
    const pending = new Map();
    const send = (method, params = {}) => new Promise((resolve) => {
        pending.set(++id, resolve);
        ws.send(JSON.stringify({ id, method, params }));
    });
    ws.onmessage = (e) => {
        const msg = JSON.parse(e.data);
        if (msg.id && pending.has(msg.id)) pending.get(msg.id)(msg.result);
    };
    ws.onopen = async () => {
        await send('Page.enable');
        await send('Page.navigate', { url });
        for (let i = 0; i < 100; ++i) {
            const r = await send('Runtime.evaluate', { expression: "!!window.__frustum3dTest", returnByValue: true });
            if (r && r.result && r.result.value) break;
            await new Promise((ok) => setTimeout(ok, 100));
        }
        const at = { x: Number(x), y: Number(y), button: 'left', clickCount: 1 };
        await send('Input.dispatchMouseEvent', Object.assign({ type: 'mouseMoved' }, at));
        await send('Input.dispatchMouseEvent', Object.assign({ type: 'mousePressed' }, at));
        await send('Input.dispatchMouseEvent', Object.assign({ type: 'mouseReleased' }, at));
        await new Promise((ok) => setTimeout(ok, 300));
        const r = await send('Runtime.evaluate', {
            expression: "document.getElementById('frustum3d-info').textContent", returnByValue: true });
        finish(0, { info: r.result.value });
    };
});
browser.on('exit', () => {
    exited = true;
    finish(3, { error: 'browser exited', stderr: stderr.slice(-500) });
});
