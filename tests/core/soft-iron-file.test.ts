/**
 * A calibration file's soft iron (issue #20, item 2): a phone's real correction is accepted,
 * matrices that flatten, mirror, squash or rescale the field are refused with the reason.
 */
import { describe, expect, it } from 'vitest';
import { calibrationFromJson, calibrationToJson, CalibrationFileError } from '../../src/core/calibration/json';
import { fitCalibration } from '../../src/node/fit-calibration';
import { loadTraceFile } from '../../src/node/trace-file';

const file = (softIron: number[][]) => ({
  solver: '10',
  offset: [10, -5, 40],
  softIron,
  fieldStrength: 49.8,
  fitErrorPercent: 1,
  samplesUsed: 200,
  coverage: 0.8,
});

describe('calibration files: the soft-iron matrix', () => {
  it("the app's own fits of real calibration runs (a Nexus 5, an HMC5883L with ~20% gain mismatch) are accepted as written", () => {
    for (const run of ['tests/traces/tyrex/nexus5_magcal_d1.trace.json.gz', 'tests/traces/sunsided/hmc5883l_full_sphere.trace.json.gz']) {
      const fitted = fitCalibration(loadTraceFile(run)).calibration;
      expect(fitted, run).not.toBeNull();
      const json = JSON.parse(JSON.stringify(calibrationToJson(fitted!)));
      expect(() => calibrationFromJson(json, run)).not.toThrow();
    }
  });

  it('a mild, real-looking correction (axes 10% apart, a small cross term) is accepted', () => {
    expect(() =>
      calibrationFromJson(
        file([
          [1.08, 0.03, 0],
          [0.03, 0.97, -0.02],
          [0, -0.02, 0.95],
        ]),
        'mild.json',
      ),
    ).not.toThrow();
  });

  it.each([
    [
      'singular (issue #20: "fit error 1.00%, good", 46° off)',
      [
        [1, 1, 0],
        [1, 1, 0],
        [0, 0, 1],
      ],
      /positive definite/,
    ],
    [
      'x and y swapped (a mirror: 84° off)',
      [
        [0, 1, 0],
        [1, 0, 0],
        [0, 0, 1],
      ],
      /positive definite/,
    ],
    [
      'z mirrored',
      [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, -1],
      ],
      /positive definite/,
    ],
    [
      'one axis squashed to a fifth',
      [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 0.2],
      ],
      /stretches one axis 5\.00× more than another/,
    ],
    [
      'strongly correlated axes (eigenvalues 1.9 and 0.1)',
      [
        [1, 0.9, 0],
        [0.9, 1, 0],
        [0, 0, 1],
      ],
      /stretches one axis 19\.0×/,
    ],
    [
      'the field scaled ×2 (determinant 8)',
      [
        [2, 0, 0],
        [0, 2, 0],
        [0, 0, 2],
      ],
      /determinant 8\.00, outside \[0\.25, 4\]/,
    ],
  ])('%s is refused with the reason', (_name, softIron, reason) => {
    expect(() => calibrationFromJson(file(softIron), 'cal.json')).toThrow(CalibrationFileError);
    expect(() => calibrationFromJson(file(softIron), 'cal.json')).toThrow(reason);
  });
});
