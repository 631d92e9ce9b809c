// The viewer's CSS (system fonts only: nothing is fetched).
export const STYLE = `
.f3d-root{display:flex;gap:0;height:640px;font:13px sans-serif;color:#ddd;background:#121217;
  border:1px solid #333;position:relative}
.f3d-view{flex:1 1 auto;min-width:0;position:relative;overflow:hidden}
.f3d-view canvas{display:block}
.f3d-panel{flex:0 0 340px;overflow-y:auto;padding:8px 10px;background:#1b1b22;border-left:1px solid #333}
.f3d-panel h3{margin:8px 0 4px;font-size:14px;color:#fff}
.f3d-legend span{display:inline-block;width:12px;height:12px;margin-right:5px;vertical-align:-2px}
.f3d-legend div,.f3d-toggles label{display:block;margin:2px 0}
.f3d-info{white-space:pre-wrap;background:#101014;padding:6px;min-height:3em;font-family:monospace}
.f3d-objects{width:100%;border-collapse:collapse}
.f3d-objects td{white-space:nowrap;padding:1px 4px;border-bottom:1px solid #2a2a33;cursor:pointer}
.f3d-objects tr:hover td{background:#2a2a36}
.f3d-camera{margin:4px 0}.f3d-camera img{width:100%;display:block;border:1px solid #333}
.f3d-test .f3d-view{flex:0 0 auto}
body.f3d-page{margin:0;background:#121217}
body.f3d-page .f3d-root{height:100vh;border:0}
`;
