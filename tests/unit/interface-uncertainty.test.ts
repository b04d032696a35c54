import { describe, expect, it } from 'vitest';
import { ellipseOf, positionCov } from '../../web/src/ui/interface/viewport/layers';
import type { ScanMatchStatus } from '../../web/src/core/rust-types/ScanMatchStatus';

// The viewport's uncertainty ellipse: the 2σ half-axes along the covariance's eigenvectors.
describe('ellipseOf', () => {
  it('gives the axes of an axis-aligned covariance', () => {
    const e = ellipseOf({ xx: 400, xy: 0, yy: 100 });
    expect(e?.a_mm).toBeCloseTo(40, 9); // 2 × √400
    expect(e?.b_mm).toBeCloseTo(20, 9);
    expect(e?.angle_rad).toBeCloseTo(0, 9);
  });

  it('turns with the correlation: eigenvalues 400 and 100 at 45°', () => {
    // R(45°) diag(400, 100) R(45°)ᵀ = [[250, 150], [150, 250]].
    const e = ellipseOf({ xx: 250, xy: 150, yy: 250 });
    expect(e?.a_mm).toBeCloseTo(40, 9);
    expect(e?.b_mm).toBeCloseTo(20, 9);
    expect(e?.angle_rad).toBeCloseTo(Math.PI / 4, 9);
    expect(ellipseOf({ xx: 250, xy: -150, yy: 250 })?.angle_rad).toBeCloseTo(-Math.PI / 4, 9);
  });

  it('refuses what is not a covariance', () => {
    expect(ellipseOf({ xx: -1, xy: 0, yy: 1 })).toBeNull();
    expect(ellipseOf({ xx: NaN, xy: 0, yy: 1 })).toBeNull();
  });

  it('reads the scan matcher status and the wall landmarks\' uncertainty', () => {
    const scan: ScanMatchStatus = { tries: 1, matches: 1, window_points: 0, reference_hits: 0, sd_x_mm: 30, sd_y_mm: 10, cov_xy_mm2: 5, sd_heading_deg: 1, last_support: 1, lost: false };
    expect(positionCov(scan)).toEqual({ xx: 900, xy: 5, yy: 100 });
    expect(positionCov({ sd_x_mm: 400, sd_y_mm: 300, cov_xy_mm2: -1500 })).toEqual({ xx: 160000, xy: -1500, yy: 90000 });
    expect(positionCov(null)).toBeNull();
  });
});
