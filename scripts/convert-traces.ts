/**
 * Converts third-party recordings (../shared/traces/) into trace format v1, so the next
 * dataset is one command away: `npx tsx scripts/convert-traces.ts SOURCE_DIR`.
 *
 * - Tyrex Nexus 5 (already v1 upstream): copied, gzipped, unchanged.
 * - sunsided HMC5883L + MPU6050 (CSV): gauss → µT (×100); the accelerometer's gravity sign
 *   negated to specific force, g → m/s²; gyro offset removed, X and Y signs fixed, deg/s →
 *   rad/s (all as the dataset README measured); board axes (X forward, Y left, Z up) → device
 *   frame (x right = −Y, y top = X, z out = Z), so the board's +X heading is the trace's
 *   `screen-up`. Rows stay at the magnetometer times, as in the CSV.
 */
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';

const G = 9.80665;
const src = process.argv[2] ?? '../shared/traces';
const out = 'tests/traces';

function writeGz(file: string, json: unknown): void {
  const bytes = gzipSync(Buffer.from(JSON.stringify(json)), { level: 9 });
  writeFileSync(file, bytes);
  console.log(`${file}  ${(bytes.length / 1024).toFixed(0)} KiB`);
}

mkdirSync(join(out, 'tyrex'), { recursive: true });
for (const name of ['tyrex_nexus5_magcal_d1', 'tyrex_nexus5_magcal_d2', 'tyrex_nexus5_texting_nodist', 'tyrex_nexus5_texting_dist', 'tyrex_nexus5_ar_nodist']) {
  writeGz(join(out, 'tyrex', `${name.replace('tyrex_', '')}.trace.json.gz`), JSON.parse(readFileSync(join(src, 'v1', `${name}.trace.json`), 'utf8')));
}

const r = (v: number, d: number) => Math.round(v * 10 ** d) / 10 ** d;
const GYRO_OFFSET_DEG_S = [4.53, 0.05, 1.12];

function sunsided(csvName: string, outName: string, notes: string): void {
  const lines = readFileSync(join(src, csvName), 'utf8').trim().split('\n');
  const head = lines[0].split(',');
  const col = (n: string) => {
    const i = head.indexOf(n);
    if (i < 0) throw new Error(`${csvName}: no column ${n}`);
    return i;
  };
  const c = Object.fromEntries(['t_s', 'acc_x', 'acc_y', 'acc_z', 'gyro_x', 'gyro_y', 'gyro_z', 'mag_x', 'mag_y', 'mag_z'].map((n) => [n, col(n)]));
  const mag: number[][] = [],
    acc: number[][] = [],
    gyro: number[][] = [];
  let lastT = -Infinity;
  for (const line of lines.slice(1)) {
    const v = line.split(',').map(Number);
    let t = r(v[c.t_s] * 1000, 3);
    if (t < lastT) continue; // never seen, but the format forbids it
    if (t === lastT) t = lastT; // bursts share a time: allowed (non-decreasing)
    lastT = t;
    // board (X forward, Y left, Z up) → device (x right, y top, z out)
    const toDevice = (x: number, y: number, z: number) => [-y, x, z];
    const [mx, my, mz] = toDevice(v[c.mag_x] * 100, v[c.mag_y] * 100, v[c.mag_z] * 100);
    const [ax, ay, az] = toDevice(-v[c.acc_x] * G, -v[c.acc_y] * G, -v[c.acc_z] * G);
    const rad = Math.PI / 180;
    const [gx, gy, gz] = toDevice(
      -(v[c.gyro_x] - GYRO_OFFSET_DEG_S[0]) * rad,
      -(v[c.gyro_y] - GYRO_OFFSET_DEG_S[1]) * rad,
      (v[c.gyro_z] - GYRO_OFFSET_DEG_S[2]) * rad,
    );
    mag.push([t, r(mx, 3), r(my, 3), r(mz, 3)]);
    acc.push([t, r(ax, 4), r(ay, 4), r(az, 4)]);
    gyro.push([t, r(gx, 5), r(gy, 5), r(gz, 5)]);
  }
  writeGz(join(out, 'sunsided', `${outName}.trace.json.gz`), {
    format: 'compass-trace',
    version: 1,
    meta: {
      recordedAt: '2019-01-01T00:00:00Z',
      device: 'HMC5883L + MPU6050 breadboard (not a phone)',
      source: `converted from sunsided/sensor-fusion (EUPL-1.2) commit f16045a9d1d4f9037a183f436fe3c098a38ad99d via ../shared/traces/${csvName} by scripts/convert-traces.ts`,
      notes: `${notes} Recording date and place are not documented (recordedAt is a placeholder; the dip of ~66° fits central Europe), so there is no location. Units converted: gauss ×100 → µT, accelerometer negated and ×9.80665, gyro offset (4.53, 0.05, 1.12)°/s removed, X and Y gyro signs fixed, → rad/s. Board axes X forward, Y left, Z up mapped to device x = −Y, y = X, z = Z: the board's +X heading is screen-up.`,
    },
    magnetometer: mag,
    accelerometer: acc,
    gyroscope: gyro,
  });
}

/** x-io Fusion's example: g → m/s², deg/s → rad/s, the magnetometer's repeated values (it updates at ~20 Hz) dropped; sensor X forward, Y left, Z up → device frame as for the boards. */
function xio(): void {
  const lines = readFileSync(join(src, 'xio_fusion_sensor_data.csv'), 'utf8').trim().split('\n');
  const mag: number[][] = [],
    acc: number[][] = [],
    gyro: number[][] = [];
  let last = '';
  const rad = Math.PI / 180;
  for (const line of lines.slice(1)) {
    const v = line.split(',').map(Number);
    const t = r(v[0] * 1000, 3);
    const toDevice = (x: number, y: number, z: number) => [-y, x, z];
    const [gx, gy, gz] = toDevice(v[1] * rad, v[2] * rad, v[3] * rad);
    const [ax, ay, az] = toDevice(v[4] * G, v[5] * G, v[6] * G);
    gyro.push([t, r(gx, 6), r(gy, 6), r(gz, 6)]);
    acc.push([t, r(ax, 5), r(ay, 5), r(az, 5)]);
    const key = `${v[7]},${v[8]},${v[9]}`;
    if (key !== last) {
      last = key;
      const [mx, my, mz] = toDevice(v[7], v[8], v[9]);
      mag.push([t, r(mx, 4), r(my, 4), r(mz, 4)]);
    }
  }
  writeGz(join(out, 'xio', 'fusion_sensor_data.trace.json.gz'), {
    format: 'compass-trace',
    version: 1,
    meta: {
      recordedAt: '2021-01-01T00:00:00Z',
      device: 'x-io Technologies IMU (the example file of x-io Fusion)',
      source:
        'converted from xioTechnologies/Fusion (MIT) commit d69784c8f7058a6545802b8852d26d6fcfd5e119, Examples/Python/sensor_data.csv, by scripts/convert-traces.ts',
      notes:
        "No truth, date or place (recordedAt is a placeholder). 0-12 s still, 12-40 s tilts at a steady heading, 40-60 s yaw turns, 60-75 s a fast spin (~840° in 5 s), ~100-120 s still but the magnetometer disturbed, 120-135 s still. The magnetometer is already calibrated (|B| ≈ 43.5 µT) and updates at ~20 Hz: repeated values were dropped. g → m/s², deg/s → rad/s; sensor X forward, Y left, Z up → device x = −Y, y = X, z = Z, so the sensor's +X heading is screen-up.",
    },
    magnetometer: mag,
    accelerometer: acc,
    gyroscope: gyro,
  });
}

mkdirSync(join(out, 'xio'), { recursive: true });
xio();
// The peer headings, one row per source row, copied unchanged.
mkdirSync(join(out, 'reference'), { recursive: true });
for (const f of [
  'tyrex_nexus5_texting_nodist',
  'tyrex_nexus5_texting_dist',
  'tyrex_nexus5_ar_nodist',
  'xio_fusion_sensor_data',
  'sunsided_hmc5883l_roll_tilt_45_90',
]) {
  writeFileSync(join(out, 'reference', `${f}.csv.gz`), gzipSync(readFileSync(join(src, 'reference', `${f}.csv`)), { level: 9 }));
}

mkdirSync(join(out, 'sunsided'), { recursive: true });
sunsided(
  'sunsided_hmc5883l_full_sphere.csv',
  'hmc5883l_full_sphere',
  'One 106 s hand rotation covering the whole sphere; raw, uncalibrated field with ~20% gain mismatch between axes.',
);
sunsided(
  'sunsided_hmc5883l_roll_tilt_45_90.csv',
  'hmc5883l_roll_tilt_45_90',
  '36.7 s: plateaus at about 340°, 30°, 80° and 350° (+X heading) while the board rolls and pitches through ±90°.',
);
