// Export of the robot's maps from the page: the robot (exploration) map as ROS map_server PGM + YAML
// (two downloads, the YAML naming the PGM) or as a greyscale PNG, the heat map as an RGBA PNG. The
// buttons sit in a "Maps" box; the same actions open from a right click on any viewport (the robot
// map's context). The maps come from the core worker (its maps blob), made into files by the core.
import { loadCore } from '../../core/load';
import { heatMapPng, robotMapFiles, robotMapPng } from '../../core/map-files';
import { btn, h } from '../dom';
import { download, fileStem } from '../download';

export interface ExportHost {
  /** The Core's maps blob as fresh as the worker can give it, or null when no Core has run. */
  mapsBlob(): Promise<Uint8Array | null>;
  /** The heat colours in force (`#rrggbb`). */
  heatColors(): { open: string; collision: string };
  log(level: 'info' | 'warning' | 'error', message: string): void;
}

type Action = { id: string; label: string; run: () => Promise<void> };

export class MapExport {
  readonly root: HTMLElement;
  private readonly actions: Action[];
  private menu: HTMLElement | null = null;

  constructor(private readonly host: ExportHost) {
    this.actions = [
      { id: 'export-robot-map-pgm', label: 'Robot map → PGM + YAML (ROS map_server)', run: () => this.robotPgm() },
      { id: 'export-robot-map-png', label: 'Robot map → PNG', run: () => this.robotPng() },
      { id: 'export-heat-map-png', label: 'Heat map → PNG', run: () => this.heatPng() },
    ];
    this.root = h('fieldset', { id: 'map-export' }, h('legend', {}, 'Export maps'),
      ...this.actions.map((a) => h('div', { class: 'row' }, btn(a.label, () => void a.run(), { id: a.id }))),
    );
  }

  /** A right click on `target` opens the export actions there. */
  contextMenuOn(target: HTMLElement): void {
    target.addEventListener('contextmenu', (e) => {
      e.preventDefault();
      this.openMenu(target.ownerDocument, e.clientX, e.clientY);
    });
  }

  private openMenu(doc: Document, x: number, y: number): void {
    this.closeMenu();
    const menu = h('div', { class: 'map-context-menu', id: 'map-context-menu', role: 'menu', style: `left:${x}px;top:${y}px` },
      ...this.actions.map((a) => btn(a.label, () => {
        this.closeMenu();
        void a.run();
      }, { role: 'menuitem', 'data-action': a.id })),
    );
    doc.body.append(menu);
    this.menu = menu;
    const away = (ev: Event): void => {
      if (ev instanceof KeyboardEvent && ev.key !== 'Escape') return;
      if (ev.target instanceof Node && menu.contains(ev.target) && !(ev instanceof KeyboardEvent)) return;
      this.closeMenu();
      doc.removeEventListener('pointerdown', away, true);
      doc.removeEventListener('keydown', away, true);
    };
    doc.addEventListener('pointerdown', away, true);
    doc.addEventListener('keydown', away, true);
  }

  private closeMenu(): void {
    this.menu?.remove();
    this.menu = null;
  }

  private async blob(what: string): Promise<Uint8Array | null> {
    const b = await this.host.mapsBlob();
    if (!b) this.host.log('warning', `No ${what} to export yet: connect and let the robot move first.`);
    return b;
  }

  private async guarded(what: string, f: () => Promise<void>): Promise<void> {
    try {
      await f();
    } catch (e) {
      this.host.log('error', `Export of the ${what} failed: ${(e as Error).message}`);
    }
  }

  private robotPgm(): Promise<void> {
    return this.guarded('robot map', async () => {
      const blob = await this.blob('robot map');
      if (!blob) return;
      const files = robotMapFiles(await loadCore(), blob, fileStem('robot-map'));
      download(document, files.pgmName, files.pgm, 'image/x-portable-graymap');
      download(document, files.yamlName, files.yaml, 'application/yaml');
      this.host.log('info', `Robot map exported: ${files.yamlName} + ${files.pgmName} (ROS map_server: 0 occupied, 254 free, 205 unknown).`);
    });
  }

  private robotPng(): Promise<void> {
    return this.guarded('robot map', async () => {
      const blob = await this.blob('robot map');
      if (!blob) return;
      const name = `${fileStem('robot-map')}.png`;
      download(document, name, await robotMapPng(await loadCore(), blob), 'image/png');
      this.host.log('info', `Robot map exported: ${name} (greyscale, the PGM's shades).`);
    });
  }

  private heatPng(): Promise<void> {
    return this.guarded('heat map', async () => {
      const blob = await this.blob('heat map');
      if (!blob) return;
      const c = this.host.heatColors();
      const name = `${fileStem('heat-map')}.png`;
      download(document, name, await heatMapPng(await loadCore(), blob, c.open, c.collision), 'image/png');
      this.host.log('info', `Heat map exported: ${name} (one pixel per heat cell, alpha = heat).`);
    });
  }
}
