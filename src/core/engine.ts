/**
 * The compass engine: composition only. Takes readings one at a time, in time order, and keeps
 * the state to draw. The Web Worker hosts one; `compass replay` hosts one; both feed it the same
 * way (replay.ts shows the order). Each method checks its reading at the edge and hands it to
 * the part or path that owns it (docs/architecture.md has the picture):
 *
 * - a magnetometer reading: edge checks (reading-check.ts) → calibration (parts/calibration-feed.ts)
 *   → with a gyroscope, paths/field-fused.ts; without one, paths/tilt-compass.ts;
 * - the platform's own attitude or compass: paths/platform.ts;
 * - the accelerometer and gyroscope: gravity.ts, stillness.ts, parts/attitude-inputs.ts;
 * - every heading: parts/reference-heading.ts (the axis, the filter, nothing drawn rather than
 *   a heading not believed), then parts/true-north.ts (declination, the GNSS course).
 *
 * Per reading it allocates nothing, never throws and never yields NaN: a reading it cannot use
 * is skipped and counted in `state.diagnostics.skipped`, with the last reason in `.lastSkip`.
 */
import { resetAttitude } from './attitude';
import type { Calibrator } from './calibration/calibrator';
import { type MagCalibration, applyCalibration, createIdentityCalibration } from './calibration/model';
import { updateCourse } from './course';
import type { MagneticModel } from './declination';
import { type EngineSettings, defaultEngineSettings } from './engine-settings';
import type { CourseMode, EngineState, FusedSource, SkipCounts } from './engine-state';
import { isScreenAngle } from './frames';
import { G, resetGravity, updateGravity } from './gravity';
import { resetHeadingFilter } from './heading-filter';
import { norm3 } from './norm3';
import { deviceOrientationQuaternion, quaternionUpNorth } from './orientation';
import { tiltFromAccelerometer, turnWithGyroscope } from './parts/attitude-inputs';
import { feedCalibration, keepFromCalibration, useCalibration } from './parts/calibration-feed';
import { useGyroAttitude } from './parts/heading-correction';
import { type EngineParts, createEngineParts } from './parts/parts';
import { restartClocks } from './parts/reading-clocks';
import { accelInG, clearRefused, noteAccelSize, noteRefused, refusalReason, refusedRunLasted, tooWeakForTheEarth } from './parts/refusals';
import { withholdHeading } from './parts/reference-heading';
import { refreshDeclination, refreshTrueHeading } from './parts/true-north';
import { fieldFusedHeading, fieldFusionReady } from './paths/field-fused';
import { platformAttitudeHeading, webkitHeading } from './paths/platform';
import { tiltCompassHeading } from './paths/tilt-compass';
import { type SkipReason, checkVector, isFrozen, resetFrozenCheck } from './reading-check';
import { clearRewind } from './rewind';
import { noteAccelForStillness, resetStillness } from './stillness';

export * from './engine-state';
export * from './engine-settings';

export class CompassEngine {
  readonly settings: Readonly<EngineSettings>;
  /** What a host draws (one object, reused). */
  readonly state: EngineState;
  private readonly p: EngineParts;

  constructor(settings: Partial<EngineSettings> = {}, model: MagneticModel | null = null) {
    this.settings = { ...defaultEngineSettings, ...settings };
    this.p = createEngineParts(this.settings, model);
    this.state = this.p.state;
  }

  /** The calibration in use. */
  get calibration(): MagCalibration {
    return this.p.feed.calibration;
  }
  /** The background calibrator (null when turned off). */
  get calibrator(): Calibrator | null {
    return this.p.feed.calibrator;
  }
  /** The gyroscope bias the fusion has learned, rad/s, device frame (a diagnostic: read, never write). */
  get gyroBiasRadS(): Readonly<Float64Array> {
    return this.p.attitude.biasRadS;
  }

  /** Accelerometer reading: specific force in m/s², device frame (flat and still: z ≈ +9.81). */
  accelerometer(tMs: number, x: number, y: number, z: number): boolean {
    const p = this.p,
      gr = p.gravity;
    const why = checkVector(tMs, gr.lastTMs, x, y, z, p.readings.maxAccelMs2, p.readings.clockResetMs);
    if (why) return this.skip('accelerometer', why);
    if (tMs < gr.lastTMs) this.clockReset();
    noteAccelSize(p.refusals, tMs, updateGravity(gr, tMs, x, y, z));
    noteAccelForStillness(p.stillness, tMs, x, y, z);
    p.state.diagnostics.discounted.accelerometer = gr.discounted;
    tiltFromAccelerometer(p, tMs, x, y, z);
    p.clocks.accelTMs = tMs;
    this.endRefusedRun(tMs);
    return true;
  }

  /** Gyroscope reading, rad/s, device frame: turns the fused attitude (the tilt compass does not use it). */
  gyroscope(tMs: number, x: number, y: number, z: number): boolean {
    const p = this.p;
    const why = checkVector(tMs, p.clocks.gyroTMs, x, y, z, Infinity, p.readings.clockResetMs);
    if (why && why !== 'zero-vector') return this.skip('gyroscope', why);
    if (tMs < p.clocks.gyroTMs) this.clockReset();
    p.clocks.gyroTMs = tMs;
    if (this.settings.gyroFusion) turnWithGyroscope(p, tMs, x, y, z);
    this.endRefusedRun(tMs);
    return true;
  }

  /** `screen.orientation.angle` from time tMs on. */
  screen(tMs: number, angleDeg: number): boolean {
    if (!isScreenAngle(angleDeg) || !Number.isFinite(tMs)) return this.skip('screen', 'bad-angle');
    this.state.screenAngleDeg = angleDeg;
    return true;
  }

  /**
   * Where the phone is (WGS-84, height above the ellipsoid) and the date (epoch ms, UTC) for the
   * magnetic model. Looks the declination up once; per reading nothing is recomputed.
   */
  position(latDeg: number, lonDeg: number, altKm: number, epochMs: number): boolean {
    const p = this.p;
    if (!p.model) return false;
    try {
      this.state.field = p.model.fieldAt(latDeg, lonDeg, Number.isFinite(altKm) ? altKm : 0, epochMs);
    } catch {
      return this.skip('position', 'bad-position');
    }
    refreshDeclination(p);
    return true;
  }

  /** A declination set by hand (degrees east), or null to go back to the model. */
  setManualDeclination(declinationDeg: number | null): void {
    this.p.trueNorth.manualDeclinationDeg = declinationDeg !== null && Number.isFinite(declinationDeg) ? declinationDeg : null;
    refreshDeclination(this.p);
  }

  /**
   * Replaces the magnetometer calibration in use (a copy is kept): one stored earlier, or
   * given to `replay --calibration`. Background calibration goes on from it.
   */
  setCalibration(cal: MagCalibration): void {
    useCalibration(this.p, cal);
    const magTMs = this.p.clocks.magTMs;
    if (cal.quality !== 'none') this.calibrator?.adopt(cal, magTMs > -Infinity ? magTMs : 0);
  }

  /** Forgets the calibration and the samples gathered (a new case, a reset by the user). */
  resetCalibration(): void {
    this.calibrator?.reset();
    useCalibration(this.p, createIdentityCalibration());
    this.state.calibrationSamples = 0;
    this.state.calibrationCoverage = 0;
    this.state.calibrationRefusal = null;
  }

  /**
   * Magnetometer reading, µT, device frame, as the browser reports it. Produces a new heading
   * when gravity is known; returns whether it did.
   */
  magnetometer(tMs: number, x: number, y: number, z: number): boolean {
    const p = this.p,
      gr = p.gravity,
      m = p.scratch.magUt;
    if (!this.admitMagnetometer(tMs, x, y, z)) return false;
    m[0] = x;
    m[1] = y;
    m[2] = z;
    applyCalibration(m, m, p.feed.calibration);
    if (!gr.have) {
      feedCalibration(p, tMs, x, y, z);
      return withholdHeading(p, 'no-accelerometer');
    }
    if (tMs - gr.lastTMs > p.clocks.settings.maxGravityAgeMs) return withholdHeading(p, 'stale-accelerometer');
    if (accelInG(p.refusals, gr.lastTMs)) return withholdHeading(p, 'accelerometer-unit-error');
    const fuse = useGyroAttitude(p, tMs, 'magnetometer') && fieldFusionReady(p);
    const ok = fuse ? fieldFusedHeading(p, tMs, m) : tiltCompassHeading(p, tMs, m);
    // A field whose strength is not the local one's is a magnet's, not the phone's: it teaches the
    // calibration nothing (parts/calibration-feed.ts says when a reading is kept from it).
    if (!keepFromCalibration(p, tMs)) feedCalibration(p, tMs, x, y, z);
    if (!ok) return false;
    refreshTrueHeading(p);
    return true;
  }

  /** The magnetometer reading's edge: refused (counted, and a run of refusals said), frozen, or taken as this reading's time. */
  private admitMagnetometer(tMs: number, x: number, y: number, z: number): boolean {
    const p = this.p;
    const why = checkVector(tMs, p.clocks.magTMs, x, y, z, p.readings.maxFieldUt, p.readings.clockResetMs) ?? this.unitCheck(x, y, z);
    if (why) return this.refuseMagnetometer(tMs, why, x, y, z);
    clearRefused(p.refusals);
    if (tMs < p.clocks.magTMs) this.clockReset();
    p.clocks.magTMs = tMs;
    if (isFrozen(p.frozen, tMs, x, y, z, p.readings.frozenAfterMs)) {
      this.skip('magnetometer', 'frozen');
      return withholdHeading(p, 'frozen-magnetometer');
    }
    this.state.tMs = tMs;
    return true;
  }

  /** A field of the size the Earth's has in another unit (gauss: about a hundredth) is refused as such. */
  private unitCheck(x: number, y: number, z: number): SkipReason | null {
    return tooWeakForTheEarth(this.p.refusals.settings, norm3(x, y, z), this.modelFieldUt()) ? 'out-of-range' : null;
  }

  /** A refused magnetometer reading: counted, and once they run on, no heading with the reason (never the last one left standing). */
  private refuseMagnetometer(tMs: number, why: SkipReason, x: number, y: number, z: number): false {
    const p = this.p;
    this.skip('magnetometer', why);
    const reason = refusalReason(p.refusals.settings, why, norm3(x, y, z), this.modelFieldUt());
    if (noteRefused(p.refusals, tMs, reason)) withholdHeading(p, reason);
    return false;
  }

  /** The model's field strength at the position, µT (NaN without one). */
  private modelFieldUt(): number {
    return this.state.field ? this.state.field.totalIntensityUt : NaN;
  }

  /**
   * An attitude the operating system has fused, as a device→ENU quaternion [x, y, z, w]
   * referenced to magnetic north (AbsoluteOrientationSensor with `referenceFrame: 'device'`).
   */
  orientationQuaternion(tMs: number, qx: number, qy: number, qz: number, qw: number, source: FusedSource): boolean {
    const v = this.p.scratch;
    if (!Number.isFinite(tMs)) return this.skip('orientation', 'non-finite');
    if (tMs < this.p.clocks.orientationTMs) return this.skip('orientation', 'time-backwards');
    if (!quaternionUpNorth(v.upDevice, v.northDevice, qx, qy, qz, qw)) return this.skip('orientation', 'out-of-range');
    return platformAttitudeHeading(this.p, tMs, source);
  }

  /** `deviceorientationabsolute` angles, degrees (W3C DeviceOrientation: Z-X'-Y'' device→ENU). */
  orientationAngles(tMs: number, alphaDeg: number, betaDeg: number, gammaDeg: number): boolean {
    const v = this.p.scratch,
      q = v.quat;
    if (!Number.isFinite(tMs)) return this.skip('orientation', 'non-finite');
    if (tMs < this.p.clocks.orientationTMs) return this.skip('orientation', 'time-backwards');
    if (!deviceOrientationQuaternion(q, alphaDeg, betaDeg, gammaDeg)) return this.skip('orientation', 'non-finite');
    quaternionUpNorth(v.upDevice, v.northDevice, q[0], q[1], q[2], q[3]);
    return platformAttitudeHeading(this.p, tMs, 'deviceorientationabsolute');
  }

  /**
   * iOS: `webkitCompassHeading` (magnetic, degrees clockwise, of the device's top edge) and
   * `webkitCompassAccuracy` (± degrees; negative: not calibrated), with the event's beta and gamma.
   */
  compassHeading(tMs: number, headingOfTopDeg: number, accuracyDeg: number, betaDeg = NaN, gammaDeg = NaN): boolean {
    if (!Number.isFinite(tMs) || !Number.isFinite(headingOfTopDeg)) return this.skip('orientation', 'non-finite');
    if (tMs < this.p.clocks.orientationTMs) return this.skip('orientation', 'time-backwards');
    return webkitHeading(this.p, tMs, headingOfTopDeg, accuracyDeg, betaDeg, gammaDeg);
  }

  /** Whether a reliable GNSS course is offered beside the heading or, in a vehicle, shown instead (from the next reading on). */
  setCourseMode(mode: CourseMode): void {
    this.p.trueNorth.courseMode = mode;
  }

  /**
   * The GNSS course's velocity (m/s, degrees from true north; NaN when the receiver gives none).
   * Replay feeds it from the trace's geolocation rows, the page from `watchPosition`.
   */
  course(tMs: number, speedMps: number, courseDeg: number): boolean {
    if (!updateCourse(this.p.course, tMs, speedMps, courseDeg)) return this.skip('position', 'bad-position');
    refreshTrueHeading(this.p);
    return true;
  }

  /** A refused magnetometer reading followed by silence: by the other streams' clock, the heading goes too. */
  private endRefusedRun(tMs: number): void {
    const p = this.p,
      r = p.refusals;
    if (r.reason !== null && this.state.magneticHeadingDeg !== null && this.state.source === 'magnetometer' && refusedRunLasted(r, tMs))
      withholdHeading(p, r.reason);
  }

  /** A stream's clock went back far: start every stream's clock and the filters afresh. */
  private clockReset(): void {
    const p = this.p;
    p.state.diagnostics.clockResets++;
    resetGravity(p.gravity);
    restartClocks(p.clocks);
    resetFrozenCheck(p.frozen);
    resetHeadingFilter(p.filter);
    resetAttitude(p.attitude);
    clearRewind(p.rewind);
    resetStillness(p.stillness);
    p.state.fused = false;
    p.correction.confirmed = false;
    p.tiltCompass.cleanFieldSeen = false;
  }

  private skip(stream: keyof SkipCounts, reason: SkipReason): false {
    const d = this.state.diagnostics;
    d.skipped[stream]++;
    if (d.lastSkip) {
      d.lastSkip.stream = stream;
      d.lastSkip.reason = reason;
    } else d.lastSkip = { stream, reason };
    return false;
  }
}

/** Standard gravity, m/s² (re-exported for hosts and tests). */
export { G };
