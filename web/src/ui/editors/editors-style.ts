// The editors' styles (the Interface's dark panels; class names prefixed ed-).
export const EDITORS_CSS = `
.ed-root { font: 13px/1.35 system-ui, sans-serif; }
.ed-tasks .ed-task-list { display: flex; flex-direction: column; gap: 2px; margin-bottom: 4px; }
.ed-task { display: grid; grid-template-columns: 1fr auto 60px 34px auto auto auto; gap: 4px; align-items: center;
  padding: 2px 4px; border-radius: 4px; background: var(--panel-2, #1b242d); font-size: 12px; }
.ed-task[data-state=Running] { outline: 1px solid var(--accent, #4cc9f0); }
.ed-task[data-state=Finished] .ed-task-state { color: var(--ok, #80ed99); }
.ed-task[data-state=Failed] .ed-task-state, .ed-task[data-state=Interrupted] .ed-task-state { color: #ffb3c1; }
.ed-task progress { width: 60px; }
.ed-task button { padding: 0 5px; }
.ed-empty { color: #8a9aa8; font-style: italic; }
.ed-add { border-top: 1px solid var(--line, #26323d); margin-top: 4px; padding-top: 4px; }
.ed-form { display: flex; flex-direction: column; gap: 3px; }
.ed-field { display: grid; grid-template-columns: 82px 1fr; gap: 2px 6px; align-items: center; }
.ed-root .ed-field input, .ed-root .ed-field select { min-width: 0; width: 100%; box-sizing: border-box; }
.ed-field .ed-hint { grid-column: 2; }
.ed-hint { color: #8a9aa8; font-size: 11px; }
.ed-desc { color: #9fb0be; font-size: 11px; }
.ed-status { min-height: 1.2em; font-size: 12px; white-space: pre-wrap; }
.ed-status[data-error=true] { color: #ffb3c1; }
.ed-status[data-error=false] { color: var(--ok, #80ed99); }
.ed-settings { border: 1px solid var(--line, #26323d); border-radius: 6px; padding: 6px 8px; background: var(--panel, #151c23); margin-bottom: 8px; }
.ed-settings > summary { font-weight: 600; cursor: pointer; }
.ed-settings input[type=search] { width: 100%; box-sizing: border-box; margin: 4px 0; }
.ed-settings textarea { width: 100%; box-sizing: border-box; font: 11px ui-monospace, monospace; }
.ed-settings-body { max-height: 420px; overflow-y: auto; }
.ed-group > summary { cursor: pointer; color: var(--accent, #4cc9f0); margin: 2px 0; }
.ed-setting { display: grid; grid-template-columns: 1fr 90px auto; gap: 1px 6px; align-items: center; padding: 3px 0;
  border-bottom: 1px solid var(--line, #26323d); }
.ed-setting[hidden] { display: none; }
.ed-setting .ed-name { font-size: 12px; word-break: break-all; }
.ed-setting[data-changed=true] .ed-name { color: var(--warn, #ffd166); }
.ed-setting input[type=text], .ed-setting select { width: 90px; box-sizing: border-box; }
.ed-setting .ed-hint { grid-column: 1 / span 2; }
.ed-setting .ed-desc { grid-column: 1 / span 3; }
.ed-setting[data-invalid=true] input { outline: 2px solid #ef476f; }
.ed-error { grid-column: 1 / span 3; color: #ffb3c1; font-size: 12px; }
.ed-error:empty { display: none; }
.ed-tools { display: inline-flex; gap: 2px; }
.ed-tools button[aria-pressed=true] { background: #1e6fd9; color: #fff; }
.ed-readout { flex-basis: 100%; font: 11px ui-monospace, monospace; color: #cfe0ee; white-space: nowrap; overflow: hidden;
  text-overflow: ellipsis; height: 1.4em; }
`;
