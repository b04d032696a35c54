// The Home Base as the page draws and places it: the emitter pose (x, y, heading of the beams), where
// the robot sits on the contacts, the red and green buoy sectors and the force field, and the text form
// of the `home_base.pose` setting. Pure functions, so the placement math is unit-tested.
//
// The figures mirror core-rs/emulator/src/home_base.rs (the emulator crate keeps them crate-private and
// the page only draws them; the emulator alone decides what the robot receives).
import type { Pose } from '../../../core/types';

/** The robot's centre on the contacts, mm in front of the emitter. */
export const CONTACT_OFFSET_MM = 200;
/** Each buoy reaches this far to its side of the centre line, and both overlap ±BUOY_OVERLAP_DEG on it. */
export const BUOY_SECTOR_DEG = 60;
export const BUOY_OVERLAP_DEG = 6;
export const BUOY_RANGE_MM = 2500;
export const FORCE_FIELD_RANGE_MM = 600;
export const FORCE_FIELD_HALF_ANGLE_DEG = 90;
/** A press that moves less than this (screen px) places the base with the heading field's value. */
export const DRAG_MIN_PX = 8;

/** The floor direction of a heading: θ faces (cos θ, −sin θ) because y points down (ARCHITECTURE.md). */
export function forward(headingDeg: number): [number, number] {
  const t = (headingDeg * Math.PI) / 180;
  return [Math.cos(t), -Math.sin(t)];
}

/** The heading from one floor point towards another, degrees in (−180, 180]. */
export function headingTowards(from: [number, number], to: [number, number]): number {
  return normalizeDeg((Math.atan2(-(to[1] - from[1]), to[0] - from[0]) * 180) / Math.PI);
}

export function normalizeDeg(d: number): number {
  const n = ((((d + 180) % 360) + 360) % 360) - 180;
  return n === -180 ? 180 : n;
}

/** Where the robot's centre is when it sits on the contacts, facing the base. */
export function dockedPose(base: Pose): Pose {
  const [dx, dy] = forward(base.heading_deg);
  return { x_mm: base.x_mm + dx * CONTACT_OFFSET_MM, y_mm: base.y_mm + dy * CONTACT_OFFSET_MM, heading_deg: normalizeDeg(base.heading_deg + 180) };
}

/**
 * The base placed by a press at `down` and a release at `up` (floor mm): a drag points the beams from
 * the press towards the release (rounded to 1°); a click (shorter than `DRAG_MIN_PX` on screen, given
 * as `dragPx`) keeps `headingDeg`, the heading field's value.
 */
export function placedBase(down: [number, number], up: [number, number], dragPx: number, headingDeg: number): Pose {
  const heading = dragPx >= DRAG_MIN_PX ? Math.round(headingTowards(down, up)) : normalizeDeg(headingDeg);
  return { x_mm: Math.round(down[0]), y_mm: Math.round(down[1]), heading_deg: heading === -180 ? 180 : heading };
}

/** The `home_base.pose` setting's text: "x_mm,y_mm,heading_deg". */
export function poseText(p: Pose): string {
  const n = (v: number): string => String(Math.round(v * 10) / 10);
  return `${n(p.x_mm)},${n(p.y_mm)},${n(p.heading_deg)}`;
}

/** A fan of floor points from the emitter between two angles off the beams' heading (positive = the base's left). */
export function sectorPolygon(base: Pose, fromDeg: number, toDeg: number, rangeMm: number, stepDeg = 4): [number, number][] {
  const pts: [number, number][] = [[base.x_mm, base.y_mm]];
  const n = Math.max(1, Math.ceil(Math.abs(toDeg - fromDeg) / stepDeg));
  for (let i = 0; i <= n; i++) {
    const [dx, dy] = forward(base.heading_deg + fromDeg + ((toDeg - fromDeg) * i) / n);
    pts.push([base.x_mm + dx * rangeMm, base.y_mm + dy * rangeMm]);
  }
  return pts;
}

/** The red buoy covers the base's left (seen from the base looking out), the green its right, overlapping on the centre line. */
export function buoySectors(base: Pose): { red: [number, number][]; green: [number, number][]; field: [number, number][] } {
  return {
    red: sectorPolygon(base, -BUOY_OVERLAP_DEG, BUOY_SECTOR_DEG, BUOY_RANGE_MM),
    green: sectorPolygon(base, -BUOY_SECTOR_DEG, BUOY_OVERLAP_DEG, BUOY_RANGE_MM),
    field: sectorPolygon(base, -FORCE_FIELD_HALF_ANGLE_DEG, FORCE_FIELD_HALF_ANGLE_DEG, FORCE_FIELD_RANGE_MM),
  };
}
