// The web side's single door to the Rust core: load it once, then use the typed facades.
export { loadCore, CoreLoadError, type Wasm } from './load';
export {
  SplineLabCore,
  splineSample,
  parseSplineLabResult,
  SPLINE_KERNELS,
  type SplineKernel,
  type SplineLabSettings,
  type SplineLabResult,
  type PointMm,
} from './spline-lab';
