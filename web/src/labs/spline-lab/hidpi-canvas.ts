// A canvas that fills its container and draws in CSS pixels at the screen's real resolution.
import { h } from '../../ui/dom';

export class HiDpiCanvas {
  readonly canvas: HTMLCanvasElement;
  readonly ctx: CanvasRenderingContext2D;
  width_px = 0;
  height_px = 0;
  private readonly observer: ResizeObserver;

  constructor(container: HTMLElement, onResize: () => void, className = '') {
    this.canvas = h('canvas');
    this.canvas.className = className;
    container.append(this.canvas);
    const ctx = this.canvas.getContext('2d');
    if (!ctx) throw new Error('this browser gives no 2-D canvas context; the Spline Lab cannot draw');
    this.ctx = ctx;
    this.observer = new ResizeObserver(() => {
      if (this.resize()) onResize();
    });
    this.observer.observe(container);
    this.resize();
  }

  /** Matches the backing store to the element's size; true when the size changed. */
  resize(): boolean {
    const rect = this.canvas.parentElement!.getBoundingClientRect();
    const w = Math.max(1, Math.floor(rect.width));
    const h = Math.max(1, Math.floor(rect.height));
    const dpr = window.devicePixelRatio || 1;
    if (w === this.width_px && h === this.height_px && this.canvas.width === Math.round(w * dpr)) return false;
    this.width_px = w;
    this.height_px = h;
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${h}px`;
    this.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    return true;
  }

  /** Pointer position in CSS pixels relative to the canvas. */
  local(e: MouseEvent): [number, number] {
    const r = this.canvas.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }
}
