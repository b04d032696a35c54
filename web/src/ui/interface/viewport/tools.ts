// The hook through which a viewport hands pointer events and drawing to tools it does not know
// (the editors' Nav Point, Task and Env Info tools, ui/editors/viewport-tools.ts, implement it).
// It lives with the viewport so the viewport never imports the editors.
import type { Camera } from './camera';

/** What the tools need of a viewport (viewport.ts's `Viewport` has these). */
export interface ToolViewport {
  readonly doc: Document;
  readonly canvas: HTMLCanvasElement;
  camera: Camera;
}

/** The hook the viewport calls; every pointer handler returns true when it used the event (no pan). */
export interface ViewportTools {
  attach(vp: ToolViewport, toolbar: HTMLElement): void;
  pointerDown(vp: ToolViewport, e: PointerEvent): boolean;
  pointerMove(vp: ToolViewport, e: PointerEvent): boolean;
  pointerUp(vp: ToolViewport, e: PointerEvent): boolean;
  draw(ctx: CanvasRenderingContext2D, vp: ToolViewport): void;
}
