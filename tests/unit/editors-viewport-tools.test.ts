// The viewport tools' pointer logic with a stand-in viewport (no DOM): Nav Point adds at the floor point
// under the click, drags the grabbed point, Alt+click deletes; Task queues a Straight Path Move only on a
// click (not a drag); the curve is re-planned when the points change; the physical map reading.
import { describe, expect, it, vi } from 'vitest';
import { toScreen, type Camera } from '../../web/src/ui/interface/viewport/camera';
import { EditorViewportTools, NavPoints, envText, physicalAt, type ToolDeps } from '../../web/src/ui/editors/viewport-tools';
import type { ToolViewport } from '../../web/src/ui/interface/viewport/tools';

function fakeElement(): HTMLElement {
  const children: unknown[] = [];
  const el = {
    className: '',
    textContent: '',
    title: '',
    type: '',
    style: {} as Record<string, string>,
    dataset: {} as Record<string, string>,
    attrs: {} as Record<string, string>,
    children,
    listeners: {} as Record<string, () => void>,
    setAttribute(k: string, v: string) {
      this.attrs[k] = v;
    },
    append(...c: unknown[]) {
      children.push(...c);
    },
    addEventListener(t: string, fn: () => void) {
      this.listeners[t] = fn;
    },
  };
  return el as unknown as HTMLElement;
}

function fakeViewport(camera: Camera): ToolViewport & { bar: HTMLElement } {
  const doc = { createElement: () => fakeElement() } as unknown as Document;
  const canvas = { style: {}, getBoundingClientRect: () => ({ left: 10, top: 20 }), setPointerCapture: () => undefined } as unknown as HTMLCanvasElement;
  return { doc, canvas, camera, bar: fakeElement() };
}

const CAM: Camera = { cx_mm: 5000, cy_mm: 4000, px_per_mm: 0.1, width_px: 800, height_px: 600 };

function ptr(vp: ToolViewport, x_mm: number, y_mm: number, extra: Partial<PointerEvent> = {}): PointerEvent {
  const [sx, sy] = toScreen(vp.camera, x_mm, y_mm);
  return { pointerId: 1, clientX: sx + 10, clientY: sy + 20, altKey: false, ...extra } as PointerEvent;
}

function deps(over: Partial<ToolDeps> = {}): ToolDeps {
  return {
    preview: vi.fn((pts: [number, number][]) => ({ curve: pts, left: [], right: [], path_length_mm: 0 })),
    queueStraightPath: vi.fn(),
    heatAt: async () => null,
    plan: () => null,
    robot: () => null,
    placeHomeBase: vi.fn(async () => 'placed'),
    removeHomeBase: vi.fn(async () => 'removed'),
    ...over,
  };
}

function select(tools: EditorViewportTools, vp: ToolViewport & { bar: HTMLElement }, name: string): void {
  tools.attach(vp, vp.bar);
  tools.select(vp, name as never);
}

describe('Nav Point tool', () => {
  it('adds a point where clicked, drags the grabbed one, Alt+click deletes', () => {
    const d = deps();
    const tools = new EditorViewportTools(d);
    const vp = fakeViewport(CAM);
    select(tools, vp, 'nav');
    expect(tools.pointerDown(vp, ptr(vp, 3000, 2000))).toBe(true);
    tools.pointerUp(vp, ptr(vp, 3000, 2000));
    tools.pointerDown(vp, ptr(vp, 6000, 5000));
    tools.pointerUp(vp, ptr(vp, 6000, 5000));
    expect(tools.nav.points).toEqual([[3000, 2000], [6000, 5000]]);
    // Grab the first (within the grab radius: 3 px off = 30 mm) and drag it.
    expect(tools.pointerDown(vp, ptr(vp, 3030, 2000))).toBe(true);
    expect(tools.pointerMove(vp, ptr(vp, 3500, 2500))).toBe(true);
    expect(tools.pointerUp(vp, ptr(vp, 3500, 2500))).toBe(true);
    expect(tools.nav.points.length).toBe(2);
    expect(tools.nav.points[0]![0]).toBeCloseTo(3500, 6);
    expect(tools.nav.points[0]![1]).toBeCloseTo(2500, 6);
    // The curve follows: re-planned for the new points (once per change, not per frame).
    const c1 = tools.currentCurve(0);
    tools.currentCurve(1);
    expect(d.preview).toHaveBeenCalledTimes(1);
    expect(c1!.curve).toEqual(tools.nav.points);
    tools.pointerDown(vp, ptr(vp, 6000, 5000, { altKey: true }));
    expect(tools.nav.points).toEqual([[3500, 2500]]);
    tools.currentCurve(2);
    expect(d.preview).toHaveBeenCalledTimes(2);
  });

  it('leaves the pointer to panning in the Pan tool', () => {
    const tools = new EditorViewportTools(deps());
    const vp = fakeViewport(CAM);
    select(tools, vp, 'pan');
    expect(tools.pointerDown(vp, ptr(vp, 1000, 1000))).toBe(false);
    expect(tools.nav.points).toEqual([]);
  });

  it('shows a planning error instead of a curve', () => {
    const tools = new EditorViewportTools(deps({ preview: () => { throw new Error('navigation curve: two equal points'); } }));
    tools.nav.add(1, 1);
    expect(tools.currentCurve(0)).toBeNull();
    expect(tools.error).toContain('two equal points');
  });

  it('picks the closest point within the radius only', () => {
    const n = new NavPoints();
    n.add(1000, 1000);
    n.add(1050, 1000);
    const [sx, sy] = toScreen(CAM, 1040, 1000);
    expect(n.pick(CAM, sx, sy)).toBe(1);
    const [fx, fy] = toScreen(CAM, 2000, 1000);
    expect(n.pick(CAM, fx, fy)).toBeNull();
  });
});

describe('Task tool', () => {
  it('queues a Straight Path Move at the clicked floor point, not after a drag', () => {
    const d = deps();
    const tools = new EditorViewportTools(d);
    const vp = fakeViewport(CAM);
    select(tools, vp, 'task');
    tools.pointerDown(vp, ptr(vp, 4200, 3100));
    tools.pointerUp(vp, ptr(vp, 4200, 3100));
    expect(d.queueStraightPath).toHaveBeenCalledWith(4200, 3100);
    tools.pointerDown(vp, ptr(vp, 4200, 3100));
    tools.pointerUp(vp, ptr(vp, 4400, 3100)); // 20 px away
    expect(d.queueStraightPath).toHaveBeenCalledTimes(1);
  });
});

describe('Environment Info', () => {
  it('reads walls (alpha 255) and floor from the physical map, and the distance to the robot', () => {
    // 2×2 px at 100 mm/px: (1,0) is a wall.
    const rgba = new Uint8Array(16);
    rgba[(0 * 2 + 1) * 4 + 3] = 255;
    const plan = { rgba, width_px: 2, height_px: 2, mm_per_px: 100 };
    expect(physicalAt(plan, 150, 50)).toBe('wall');
    expect(physicalAt(plan, 50, 150)).toBe('floor');
    expect(physicalAt(plan, 250, 50)).toBe('outside');
    expect(physicalAt(null, 0, 0)).toBe('no map');
    const t = envText({ x_mm: 1234.4, y_mm: 50, physical: 'wall', heat: { open: 0.5, collision: 0.25 }, robot_distance_mm: 1500 });
    expect(t).toBe('x 1234 mm, y 50 mm · physical: wall · heat open 50%, collision 25% · 1.50 m from the robot');
    const d = deps({ plan: () => plan, robot: () => ({ x_mm: 0, y_mm: 0 }) });
    const tools = new EditorViewportTools(d);
    const vp = fakeViewport({ cx_mm: 100, cy_mm: 100, px_per_mm: 1, width_px: 200, height_px: 200 });
    select(tools, vp, 'env');
    expect(tools.pointerMove(vp, ptr(vp, 150, 50))).toBe(false); // hovering never blocks a pan
    const readout = (vp.bar as unknown as { children: { dataset: Record<string, string>; textContent: string }[] }).children.find((c) => c.dataset.readout === 'env')!;
    expect(readout.textContent).toContain('physical: wall');
    expect(readout.textContent).toContain(`${(Math.hypot(150, 50) / 1000).toFixed(2)} m from the robot`);
  });
});

describe('Place Home Base tool', () => {
  it('a click puts the emitter there with the heading field; a drag points the beams from press to release', async () => {
    const d = deps();
    const tools = new EditorViewportTools(d);
    const vp = fakeViewport(CAM);
    select(tools, vp, 'base');
    expect(tools.pointerDown(vp, ptr(vp, 3000, 2000))).toBe(true);
    expect(tools.pointerUp(vp, ptr(vp, 3000, 2000))).toBe(true);
    expect(d.placeHomeBase).toHaveBeenLastCalledWith({ x_mm: 3000, y_mm: 2000, heading_deg: 90 });
    // Press at (4000, 3000), drag 1 m down the screen (+y): the beams point to heading −90°.
    tools.pointerDown(vp, ptr(vp, 4000, 3000));
    expect(tools.pointerMove(vp, ptr(vp, 4000, 3500))).toBe(true);
    tools.pointerUp(vp, ptr(vp, 4000, 4000));
    expect(d.placeHomeBase).toHaveBeenLastCalledWith({ x_mm: 4000, y_mm: 3000, heading_deg: -90 });
    // A drag up and to the left: 135°.
    tools.pointerDown(vp, ptr(vp, 4000, 3000));
    tools.pointerUp(vp, ptr(vp, 3000, 2000));
    expect(d.placeHomeBase).toHaveBeenLastCalledWith({ x_mm: 4000, y_mm: 3000, heading_deg: 135 });
    expect(d.placeHomeBase).toHaveBeenCalledTimes(3);
  });

  it('does nothing with a bad heading on a click, and names the value', () => {
    const d = deps();
    const tools = new EditorViewportTools(d);
    const vp = fakeViewport(CAM);
    select(tools, vp, 'base');
    const heading = findField(vp.bar, 'base-heading') as HTMLInputElement;
    heading.value = '400';
    tools.pointerDown(vp, ptr(vp, 3000, 2000));
    tools.pointerUp(vp, ptr(vp, 3000, 2000));
    expect(d.placeHomeBase).not.toHaveBeenCalled();
    const readout = findReadout(vp.bar);
    expect(readout.textContent).toContain('"400"');
    expect(readout.textContent).toContain('−180…180°');
  });

  it('other tools do not place a base', () => {
    const d = deps();
    const tools = new EditorViewportTools(d);
    const vp = fakeViewport(CAM);
    select(tools, vp, 'pan');
    expect(tools.pointerDown(vp, ptr(vp, 3000, 2000))).toBe(false);
    expect(d.placeHomeBase).not.toHaveBeenCalled();
  });
});

type FakeEl = HTMLElement & { children: unknown[]; dataset: Record<string, string> };
function walk(el: unknown, hit: (e: FakeEl) => boolean): FakeEl | null {
  if (!el || typeof el !== 'object') return null;
  const e = el as FakeEl;
  if (hit(e)) return e;
  for (const c of (e.children as unknown[] | undefined) ?? []) {
    const f = walk(c, hit);
    if (f) return f;
  }
  return null;
}
function findField(bar: HTMLElement, name: string): HTMLElement {
  return walk(bar, (e) => e.dataset?.toolField === name)!;
}
function findReadout(bar: HTMLElement): HTMLElement {
  return walk(bar, (e) => e.dataset?.readout === 'env')!;
}
