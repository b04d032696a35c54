// Floor plans from files: a ROS map_server YAML with its image (PGM or PNG; read by the core's
// codec as map_server reads it), or a lone PNG in the project's convention (alpha 255 = wall) at the
// scale the page gives. The answer is the FloorPlan the emulator runs on.
import type { Wasm } from '../../core/load';
import { floorPlanFromFiles, rgbaPng } from '../../core/map-files';
import { checkPngBlob, checkScale, MAP_LIMITS } from './map-limits';
import { loadOwn, planFromRgba, type FloorPlan } from './maps';

/** A floor plan from files and, for the saved session, its PNG in the map convention. */
export interface ImportedPlan {
  plan: FloorPlan;
  png: Uint8Array;
  /** What was read, for the page's log: "map.yaml + map.pgm (map_server, 50 mm/px)". */
  described: string;
}

const isYaml = (name: string): boolean => /\.ya?ml$/i.test(name);
const isPng = (name: string): boolean => /\.png$/i.test(name);

export async function importFloorPlan(wasm: Wasm, files: File[], pngScale_mm_per_px: number): Promise<ImportedPlan> {
  if (!files.length) throw new Error('no file given: pick a map_server .yaml with its image (.pgm or .png), or a .png floor plan');
  for (const f of files) {
    if (f.size > MAP_LIMITS.max_file_bytes) throw new Error(`${f.name} is ${f.size} bytes; a map file may have at most ${MAP_LIMITS.max_file_bytes} bytes`);
  }
  const yamls = files.filter((f) => isYaml(f.name));
  if (yamls.length > 1) throw new Error(`${yamls.length} YAML files given (${yamls.map((f) => f.name).join(', ')}); give one map's .yaml and its image`);
  const yaml = yamls[0];
  if (yaml) {
    const others = files.filter((f) => f !== yaml);
    // A PNG that claims too many pixels is refused from its header, before anything decodes it.
    for (const f of others) if (isPng(f.name)) await checkPngBlob(f.name, f);
    const companions = await Promise.all(others.map(async (f) => ({ name: f.name, bytes: new Uint8Array(await f.arrayBuffer()) })));
    let read;
    try {
      read = await floorPlanFromFiles(wasm, await yaml.text(), companions);
    } catch (e) {
      throw new Error(`${yaml.name}: ${(e as Error).message}`);
    }
    const name = yaml.name.replace(/\.ya?ml$/i, '');
    const plan = planFromRgba(name, read.rgba, read.width_px, read.height_px, read.mm_per_px, null);
    const png = await rgbaPng(read.width_px, read.height_px, read.rgba);
    return { plan, png, described: `${yaml.name} + ${read.image} (map_server, ${read.width_px}×${read.height_px} px at ${read.mm_per_px} mm/px)` };
  }
  const pngs = files.filter((f) => isPng(f.name));
  if (pngs.length === 1 && files.length === 1) {
    checkScale(pngScale_mm_per_px);
    const plan = await loadOwn(pngs[0], pngScale_mm_per_px, null);
    return { plan, png: new Uint8Array(await pngs[0].arrayBuffer()), described: `${pngs[0].name} (PNG, alpha 255 = wall, ${plan.width_px}×${plan.height_px} px at ${pngScale_mm_per_px} mm/px)` };
  }
  const names = files.map((f) => f.name).join(', ');
  throw new Error(`${names}: no map_server .yaml among them; give the .yaml with its image (.pgm or .png), or a single .png floor plan`);
}
