// The page's floor-plan import: a file picker (several files: the map_server .yaml and its image) and
// drag-and-drop onto the viewports. A plan read without error waits for the next emulator Connect;
// an error is shown beside the picker and in the log, and the map in use stays.
import { loadCore } from '../../core/load';
import { h, labelled } from '../dom';
import { importFloorPlan, type ImportedPlan } from './map-import';

export interface ImportHost {
  /** The scale for a lone PNG (the page's own-map scale field), mm/px. */
  pngScale(): number;
  log(level: 'info' | 'warning' | 'error', message: string): void;
  /** The map kept when an import fails, for the message. */
  currentMapName(): string;
  /** Told when a plan is ready (the page forgets its own-PNG pick, which this one replaces). */
  imported(p: ImportedPlan): void;
}

export class FloorPlanImport {
  readonly input = h('input', { type: 'file', multiple: '', accept: '.yaml,.yml,.pgm,.png', id: 'floor-plan-files', 'aria-label': 'Floor plan files (map_server .yaml + image, or .png)' });
  readonly status = h('div', { class: 'status', id: 'floor-plan-status', role: 'status' });
  readonly root = h('div', {}, h('div', { class: 'row' }, labelled('Floor plan files ', this.input)), this.status);
  /** The plan for the next Connect, or null. */
  pending: ImportedPlan | null = null;

  constructor(private readonly host: ImportHost) {
    this.input.addEventListener('change', () => {
      const files = [...(this.input.files ?? [])];
      // An emptied picker gives the map choice back to the Map list (or the own PNG).
      if (files.length) void this.read(files);
      else this.clear();
    });
  }

  /** Lets `target` take dropped files (the viewports). */
  acceptDrops(target: HTMLElement): void {
    target.addEventListener('dragover', (e) => {
      if (!e.dataTransfer?.types.includes('Files')) return;
      e.preventDefault();
      e.dataTransfer.dropEffect = 'copy';
      target.classList.add('drop-target');
    });
    target.addEventListener('dragleave', () => target.classList.remove('drop-target'));
    target.addEventListener('drop', (e) => {
      target.classList.remove('drop-target');
      const files = [...(e.dataTransfer?.files ?? [])];
      if (!files.length) return;
      e.preventDefault();
      void this.read(files);
    });
  }

  /** Forgets a pending plan (the user picked another map). */
  clear(): void {
    this.pending = null;
    this.input.value = '';
    this.status.textContent = '';
    this.status.dataset.error = 'false';
  }

  async read(files: File[]): Promise<void> {
    this.status.dataset.error = 'false';
    this.status.textContent = `Reading ${files.map((f) => f.name).join(', ')}…`;
    try {
      const p = await importFloorPlan(await loadCore(), files, this.host.pngScale());
      this.pending = p;
      this.status.textContent = `${p.described}; used at the next Connect.`;
      this.host.log('info', `Floor plan read: ${p.described}; the emulator runs on it from the next Connect.`);
      this.host.imported(p);
    } catch (e) {
      this.pending = null;
      this.input.value = '';
      const msg = `${(e as Error).message} The map stays ${this.host.currentMapName()}.`;
      this.status.textContent = msg;
      this.status.dataset.error = 'true';
      this.host.log('error', msg);
    }
  }
}
