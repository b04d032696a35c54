// The interface's styles, injected once per document (the pop-out windows get them too).
import { hIn } from '../dom';
export const INTERFACE_CSS = `
.emss-if { display: grid; grid-template-columns: 330px minmax(0, 1fr); grid-template-rows: 1fr 260px; gap: 8px; height: 100%;
  box-sizing: border-box; padding: 8px; font: 13px/1.35 system-ui, sans-serif; color: var(--text, #dbe3ea); background: var(--bg, #0e1318); }
.emss-if fieldset { border: 1px solid var(--line, #26323d); border-radius: 6px; margin: 0 0 8px; padding: 6px 8px 8px; background: var(--panel, #151c23); }
.emss-if legend { font-weight: 600; padding: 0 4px; }
.emss-if .side { grid-row: 1 / span 2; overflow-y: auto; }
.emss-if .row { display: flex; gap: 6px; align-items: center; margin: 4px 0; flex-wrap: wrap; }
.emss-if .row > label { display: flex; gap: 4px; align-items: center; }
.emss-if input[type=number] { width: 70px; }
.emss-if button { padding: 3px 8px; }
.emss-if .status { padding: 6px; border-radius: 4px; background: var(--panel-2, #1b242d); white-space: pre-wrap; min-height: 1.4em; }
.emss-if .status[data-state=connected] { background: #16361f; color: var(--ok, #80ed99); }
.emss-if .status[data-state=error], .emss-if .status[data-state=disconnected] { background: #3a1620; color: #ffb3c1; }
.emss-if .warning { background: #3a3113; color: var(--warn, #ffd166); padding: 6px; border-radius: 4px; }
.emss-if .estop { width: 100%; font-size: 20px; font-weight: 700; padding: 10px; color: #fff; background: #c62828;
  border: 3px solid #7f1010; border-radius: 8px; cursor: pointer; }
.emss-if .estop[data-active=true] { background: #7f1010; }
.emss-if .banner { margin: 4px 0; padding: 6px; border-radius: 4px; background: #3a1620; color: #ffb3c1; font-weight: 600; }
.emss-if .banner:empty { display: none; }
.emss-if .views { display: flex; gap: 8px; min-height: 0; }
.emss-if .views > .viewport { flex: 1; }
.viewport { display: flex; flex-direction: column; min-width: 0; min-height: 0; background: var(--panel, #151c23); border: 1px solid var(--line, #26323d);
  border-radius: 6px; overflow: hidden; }
.viewport-toolbar { display: flex; gap: 8px; align-items: center; padding: 4px 6px; border-bottom: 1px solid var(--line, #26323d);
  flex-wrap: wrap; font: 12px system-ui, sans-serif; }
.viewport-holder { flex: 1; position: relative; min-height: 120px; }
.viewport-canvas { position: absolute; inset: 0; display: block; cursor: grab; }
.emss-if .data { display: flex; flex-direction: column; background: var(--panel, #151c23); border: 1px solid var(--line, #26323d); border-radius: 6px; min-height: 0; }
.emss-if .tabs { display: flex; gap: 2px; border-bottom: 1px solid var(--line, #26323d); padding: 4px 4px 0; }
.emss-if .tabs button[aria-selected=true] { color: var(--accent, #4cc9f0); font-weight: 600; }
.emss-if .panel { flex: 1; overflow: auto; padding: 4px 8px; min-height: 0; }
.emss-if .panel[hidden] { display: none; }
.emss-if .panel-bar { display: flex; gap: 6px; align-items: center; margin-bottom: 4px; }
.emss-if .history-list { margin: 0; font: 12px ui-monospace, monospace; white-space: pre-wrap; word-break: break-word; }
.emss-if .log-warning { color: var(--warn, #ffd166); } .emss-if .log-error, .emss-if .log-collision { color: var(--error, #ef476f); }
.emss-if .log-mode { color: var(--accent, #4cc9f0); }
.emss-if .serial-cols { display: grid; grid-template-columns: 1fr 1fr; gap: 12px; }
.emss-if .hex { margin: 0; font: 12px ui-monospace, monospace; max-height: 170px; overflow: auto; }
.emss-if .serial-title { font-weight: 600; }
.emss-if .sensors { display: flex; gap: 12px; }
.emss-if .sensor-table { border-collapse: collapse; font-size: 12px; }
.emss-if .sensor-table td, .emss-if .sensor-table th { border-bottom: 1px solid var(--line, #26323d); padding: 1px 8px; text-align: left; }
.emss-if .sensor-plots { display: flex; flex-wrap: wrap; gap: 6px; align-content: flex-start; }
.joystick { position: relative; border-radius: 50%; background: radial-gradient(#2a3642, #141b22); border: 2px solid #4a5a6a;
  margin: 6px auto; user-select: none; }
.joystick-knob { position: absolute; left: calc(50% - 18px); top: calc(50% - 18px); width: 36px; height: 36px; border-radius: 50%;
  background: #1e6fd9; box-shadow: 0 1px 4px rgba(0,0,0,.4); pointer-events: none; }
body.emss-popout { margin: 0; background: #0e1318; color: #dbe3ea; font: 13px system-ui, sans-serif; } body.emss-popout .viewport { position: fixed; inset: 0; }
`;

export function injectStyles(doc: Document): void {
  if (doc.getElementById('emss-interface-css')) return;
  const s = hIn(doc, 'style');
  s.id = 'emss-interface-css';
  s.textContent = INTERFACE_CSS;
  doc.head.append(s);
}
