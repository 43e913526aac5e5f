/**
 * The compass engine: composition only. Takes readings one at a time, in time order, and keeps
 * the state to draw. The Web Worker hosts one; `compass replay` hosts one; both feed it the same
 * way (src/core/replay.ts shows the order).
 *
 * Per reading it allocates nothing, never throws and never yields NaN: a reading it cannot use
 * is skipped and counted in `state.skipped`, with the last reason in `state.lastSkip`.
 */
import { RAD_PER_DEG, wrap180, wrap360 } from './angles';
import { type AxisSelectSettings, createAxisSelect, updateAxisSelect, type AxisSelectState } from './axis-select';
import { type MagCalibration, applyCalibration, createIdentityCalibration, type CalibrationQuality } from './calibration/model';
import { Calibrator, type CalibratorSettings, type Refusal, toCalibration } from './calibration/calibrator';
import type { FieldAtPoint, MagneticModel } from './declination';
import { type Axis, type AxisMode, type ScreenAngleDeg, isScreenAngle } from './frames';
import {
  type HeadingFilterSettings, type HeadingFilterState, createHeadingFilter, resetHeadingFilter, updateHeadingFilter,
} from './heading-filter';
import { deviceOrientationQuaternion, quaternionUpNorth } from './orientation';
import { type CourseSettings, type CourseState, courseAccuracyDeg, createCourse, reliableCourseDeg, updateCourse } from './course';
import { type InterferenceReason, type InterferenceSettings, type InterferenceState, createInterference, forgetHeadingVerification, judgeInterference, restartFieldHistory, takesHeadingWhole } from './interference';
import {
  type AttitudeSettings, type AttitudeState, accelUpdate, attitudeUpNorth, createAttitude, gyroUpdate, initAttitude, magInnovationDeg, magUpdate, resetAttitude,
} from './attitude';
import { type ReadingCheckSettings, type SkipReason, checkVector, defaultReadingCheckSettings } from './reading-check';
import { type TiltResult, type TiltSettings, createTiltResult, defaultTiltSettings, tiltHeadingEuler, tiltHeadingVector } from './tilt';

export type Formulation = 'vector' | 'euler';
export type HeadingSource = 'magnetometer' | 'absolute-orientation' | 'deviceorientationabsolute' | 'webkit' | 'gnss' | 'none';
/** Sources whose attitude the operating system has already fused. */
export type FusedSource = 'absolute-orientation' | 'deviceorientationabsolute';

export interface EngineSettings {
  axisMode: AxisMode;
  formulation: Formulation;
  /** Low-pass time constant of the gravity estimate from the accelerometer, s (0 turns it off). */
  gravityTimeConstantS: number;
  /** An accelerometer reading older than this is too stale to tilt-compensate with, ms. */
  maxGravityAgeMs: number;
  /**
   * Hard-iron error assumed to remain when no calibration has been fitted, µT: the browser's
   * `Magnetometer` is already calibrated by the OS, to about this (Android's hub: ~5 µT bound).
   */
  uncalibratedResidualUt: number;
  filter: Partial<HeadingFilterSettings>;
  tilt: TiltSettings;
  axis: Partial<AxisSelectSettings>;
  readings: ReadingCheckSettings;
  /** Interference gates with the gyroscope fused, and without it (see interference.ts). */
  interference: Partial<InterferenceSettings>;
  interferenceWithoutGyro: Partial<InterferenceSettings>;
  /** Fuse the gyroscope when there is one (`compass replay --no-gyro` leaves it out). */
  gyroFusion: boolean;
  attitude: Partial<AttitudeSettings>;
  /** A gyroscope reading older than this at a magnetometer reading means there is no gyroscope now, ms. */
  maxGyroAgeMs: number;
  /**
   * `offer`: the GNSS course is reported (and the difference from the compass) but the compass is
   * shown; `vehicle`: once the course is reliable it is shown instead, with source `gnss`.
   */
  courseMode: 'offer' | 'vehicle';
  course: Partial<CourseSettings>;
  /** The accuracy model's terms (estimateAccuracyDeg); chosen on the flat clean walk, checked on the others. */
  accuracy: {
    mismatchShare: number; shakeShare: number; floorDeg: number;
    disturbedDeg: number; heldGrowthDegS: number; heldGrowthFusedDegS: number; innovationShare: number;
    /** Without a gyroscope, the doubt a disturbance left fades with this time constant, s. */
    afterDisturbanceS: number;
  };
  /** Calibrate in the background from the raw readings (`compass replay --no-calibration` turns it off). */
  backgroundCalibration: boolean;
  calibrator: Partial<CalibratorSettings>;
}

export const defaultEngineSettings: Readonly<EngineSettings> = {
  axisMode: 'auto',
  formulation: 'vector',
  gravityTimeConstantS: 0.12,
  maxGravityAgeMs: 1000,
  uncalibratedResidualUt: 2,
  filter: {},
  tilt: defaultTiltSettings,
  axis: {},
  readings: defaultReadingCheckSettings,
  interference: {},
  interferenceWithoutGyro: {},
  gyroFusion: true,
  attitude: {},
  maxGyroAgeMs: 250,
  courseMode: 'offer',
  course: {},
  accuracy: { mismatchShare: 0.2, shakeShare: 0.6, floorDeg: 1, disturbedDeg: 3, heldGrowthDegS: 10, heldGrowthFusedDegS: 0.25, innovationShare: 0.5, afterDisturbanceS: 5 },
  backgroundCalibration: true,
  calibrator: {},
};

export interface SkipCounts {
  magnetometer: number;
  accelerometer: number;
  gyroscope: number;
  screen: number;
  position: number;
  /** Fused attitudes and compass headings from the operating system. */
  orientation: number;
}

/** What a host draws. One object, reused: copy what you keep. */
export interface EngineState {
  /** Time of the latest reading used, ms on the sensors' clock. */
  tMs: number;
  /** True heading, [0, 360), null until there is one or while no declination is known. */
  headingDeg: number | null;
  /** Magnetic heading, [0, 360), null until there is one. */
  magneticHeadingDeg: number | null;
  /** Declination in use, degrees east positive, or null (unknown). */
  declinationDeg: number | null;
  /** Where the declination came from. */
  declinationSource: 'wmm' | 'manual' | 'none';
  /** The WMM answer at the position, when there is one. */
  field: FieldAtPoint | null;
  axis: Axis;
  calibration: CalibrationQuality;
  /** Bumped each time the calibration in use changes (a new fit, or one set from outside). */
  calibrationVersion: number;
  /** The background calibration's samples and their orientation coverage, [0, 1]. */
  calibrationSamples: number;
  calibrationCoverage: number;
  /** Why the last background fit was refused, or null. */
  calibrationRefusal: Refusal['reason'] | null;
  /** Whether the heading comes from the gyroscope-fused attitude (else from the tilt compass alone). */
  fused: boolean;
  /** Estimated error of `headingDeg` (1σ-ish), degrees; null when there is no heading. */
  accuracyDeg: number | null;
  /** The field is not trusted now (see interference.ts); the heading is held or carried by the gyroscope. */
  disturbed: boolean;
  disturbedReason: InterferenceReason;
  source: HeadingSource;
  /** Measured |B| after calibration, µT. */
  fieldUt: number;
  /** Measured dip of the field below the horizontal, degrees. */
  dipDeg: number;
  /** Screen normal from up, degrees (0 flat screen up, 90 upright). */
  tiltDeg: number;
  screenAngleDeg: ScreenAngleDeg;
  /** Readings skipped, per stream. */
  skipped: SkipCounts;
  /** Readings used but not trusted: accelerometer readings in free fall or under strong acceleration. */
  discounted: { accelerometer: number };
  /** Times a stream's clock jumped back by more than `clockResetMs` and was started again. */
  clockResets: number;
  lastSkip: { stream: keyof SkipCounts; reason: SkipReason | 'bad-position' | 'bad-angle' } | null;
  /** The reliable GNSS course (true north), when moving fast enough, else null. */
  gnssCourseDeg: number | null;
  gnssSpeedMps: number | null;
  /** The compass's true heading minus the GNSS course, degrees (−180, 180], when both exist. */
  courseDifferenceDeg: number | null;
  /** Why there is no heading right now, or null when there is one. */
  noHeadingReason:
    | 'no-magnetometer' | 'no-accelerometer' | 'stale-accelerometer' | 'vertical-axis' | 'field-parallel-to-gravity'
    /** iOS says its own compass is not calibrated (webkitCompassAccuracy < 0). */
    | 'os-uncalibrated'
    /** The magnetometer repeats one value exactly: it has stopped measuring. */
    | 'frozen-magnetometer'
    | null;
}

function createState(): EngineState {
  return {
    tMs: 0,
    headingDeg: null,
    magneticHeadingDeg: null,
    declinationDeg: null,
    declinationSource: 'none',
    field: null,
    axis: 'screen-up',
    calibration: 'none',
    calibrationVersion: 0,
    calibrationSamples: 0,
    calibrationCoverage: 0,
    calibrationRefusal: null,
    fused: false,
    accuracyDeg: null,
    disturbed: false,
    disturbedReason: null,
    source: 'none',
    fieldUt: 0,
    dipDeg: 0,
    tiltDeg: 0,
    screenAngleDeg: 0,
    skipped: { magnetometer: 0, accelerometer: 0, gyroscope: 0, screen: 0, position: 0, orientation: 0 },
    discounted: { accelerometer: 0 },
    clockResets: 0,
    lastSkip: null,
    gnssCourseDeg: null,
    gnssSpeedMps: null,
    courseDifferenceDeg: null,
    noHeadingReason: 'no-magnetometer',
  };
}

/** The heading error (degrees) that a field error of e µT can make in a horizontal field of h µT. */
function asinDeg(eUt: number, hUt: number): number {
  return Math.asin(Math.min(1, eUt / hUt)) / RAD_PER_DEG;
}

export class CompassEngine {
  readonly settings: EngineSettings;
  readonly state: EngineState = createState();
  calibration: MagCalibration = createIdentityCalibration();
  /** The background calibrator (null when turned off). */
  readonly calibrator: Calibrator | null;

  private readonly model: MagneticModel | null;
  private readonly filter: HeadingFilterState;
  private readonly axisSelect: AxisSelectState;
  private readonly tilt: TiltResult = createTiltResult();
  private readonly tiltFn: typeof tiltHeadingVector;
  private readonly fusedTilt: TiltResult = createTiltResult();
  private readonly attitude: AttitudeState;
  private readonly interference: InterferenceState;
  private readonly courseState: CourseState;
  /** The source the heading filter was last fed from (the shown source may be `gnss`). */
  private compassSource: HeadingSource = 'none';
  /** When the heading was last corrected by a clean field, ms (for the accuracy while it is held). */
  private lastCleanTMs = -Infinity;
  private readonly magCal = new Float64Array(3);
  private readonly gravity = new Float64Array(3);
  private gravityTMs = -Infinity;
  /** Mean square of (|a| − g) over the last second, (m/s²)²: how much the phone is being shaken. */
  private shakeVar = 0;
  private readonly lastRawMag = new Float64Array([NaN, NaN, NaN]);
  private sameMagSinceTMs = -Infinity;
  /** Doubt left over from a disturbance, degrees, fading once the field is clean. */
  private carriedDeg = 0;
  /** The last heading innovation (field against the gyroscope's heading), degrees. */
  private lastInnovationDeg = 0;
  private carriedTMs = 0;
  private haveGravity = false;
  private lastMagTMs = -Infinity;
  private lastGyroTMs = -Infinity;
  private lastOrientationTMs = -Infinity;
  private readonly upDevice = new Float64Array(3);
  private readonly northDevice = new Float64Array(3);
  private readonly quat = new Float64Array(4);
  private manualDeclinationDeg: number | null = null;
  /** Running mean of the squared innovation (raw − filtered heading), deg². */
  private innovationVarDeg2 = 0;

  constructor(settings: Partial<EngineSettings> = {}, model: MagneticModel | null = null) {
    this.settings = { ...defaultEngineSettings, ...settings };
    this.model = model;
    this.filter = createHeadingFilter(this.settings.filter);
    this.axisSelect = createAxisSelect(this.settings.axisMode, this.settings.axis);
    this.tiltFn = this.settings.formulation === 'euler' ? tiltHeadingEuler : tiltHeadingVector;
    this.calibrator = this.settings.backgroundCalibration ? new Calibrator(this.settings.calibrator) : null;
    this.attitude = createAttitude(this.settings.attitude);
    this.courseState = createCourse(this.settings.course);
    this.interference = createInterference(this.settings.interference, this.settings.interferenceWithoutGyro);
    this.state.axis = this.axisSelect.axis;
  }

  /** Accelerometer reading: specific force in m/s², device frame (flat and still: z ≈ +9.81). */
  accelerometer(tMs: number, x: number, y: number, z: number): boolean {
    const why = checkVector(tMs, this.gravityTMs, x, y, z, this.settings.readings.maxAccelMs2, this.settings.readings.clockResetMs);
    if (why) return this.skip('accelerometer', why);
    if (tMs < this.gravityTMs) { this.clockReset(); }
    const g = this.gravity;
    const tau = this.settings.gravityTimeConstantS;
    const dtS = (tMs - this.gravityTMs) / 1000;
    const norm = Math.sqrt(x * x + y * y + z * z);
    const dev = norm - 9.80665;
    this.shakeVar += (dtS > 0 && dtS < 1 ? 1 - Math.exp(-dtS / 1) : 1) * (dev * dev - this.shakeVar);
    if (!this.haveGravity || tau <= 0 || dtS > 1) {
      g[0] = x; g[1] = y; g[2] = z;
      this.haveGravity = true;
    } else {
      // Free fall (under 0.5 g) and strong acceleration (over 2 g) are not gravity: discounted.
      const notGravity = norm < 0.5 * 9.80665 || norm > 2 * 9.80665;
      if (notGravity) this.state.discounted.accelerometer++;
      const a = notGravity ? 0 : 1 - Math.exp(-dtS / tau);
      g[0] += a * (x - g[0]); g[1] += a * (y - g[1]); g[2] += a * (z - g[2]);
    }
    this.gravityTMs = tMs;
    if (this.settings.gyroFusion) accelUpdate(this.attitude, tMs, x, y, z);
    return true;
  }

  /** Gyroscope reading, rad/s, device frame: turns the fused attitude (the tilt compass does not use it). */
  gyroscope(tMs: number, x: number, y: number, z: number): boolean {
    const why = checkVector(tMs, this.lastGyroTMs, x, y, z, Infinity, this.settings.readings.clockResetMs);
    if (why && why !== 'zero-vector') return this.skip('gyroscope', why);
    if (tMs < this.lastGyroTMs) this.clockReset();
    this.lastGyroTMs = tMs;
    if (!this.settings.gyroFusion) return true;
    gyroUpdate(this.attitude, tMs, x, y, z);
    // Between magnetometer readings (Chrome's come at 10 Hz) the heading turns with the gyroscope.
    const st = this.state;
    if (st.fused && this.attitude.ready && st.magneticHeadingDeg !== null && tMs - this.lastMagTMs < this.settings.maxGyroAgeMs * 4) {
      if (this.fusedHeading(tMs)) this.refreshTrueHeading();
    }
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
    if (!this.model) return false;
    try {
      this.state.field = this.model.fieldAt(latDeg, lonDeg, Number.isFinite(altKm) ? altKm : 0, epochMs);
    } catch {
      return this.skip('position', 'bad-position');
    }
    this.refreshDeclination();
    return true;
  }

  /** A declination set by hand (degrees east), or null to go back to the model. */
  setManualDeclination(declinationDeg: number | null): void {
    this.manualDeclinationDeg = declinationDeg !== null && Number.isFinite(declinationDeg) ? declinationDeg : null;
    this.refreshDeclination();
  }

  /**
   * Replaces the magnetometer calibration in use (a copy is kept): one stored earlier, or
   * given to `replay --calibration`. Background calibration goes on from it.
   */
  setCalibration(cal: MagCalibration): void {
    this.useCalibration(cal);
    if (cal.quality !== 'none') this.calibrator?.adopt(cal, this.lastMagTMs > -Infinity ? this.lastMagTMs : 0);
  }

  /** Forgets the calibration and the samples gathered (a new case, a reset by the user). */
  resetCalibration(): void {
    this.calibrator?.reset();
    this.useCalibration(createIdentityCalibration());
    this.state.calibrationSamples = 0;
    this.state.calibrationCoverage = 0;
    this.state.calibrationRefusal = null;
  }

  private useCalibration(cal: MagCalibration): void {
    this.calibration = {
      offsetUt: Float64Array.from(cal.offsetUt),
      softIron: Float64Array.from(cal.softIron),
      fieldStrengthUt: cal.fieldStrengthUt,
      fitErrorPercent: cal.fitErrorPercent,
      quality: cal.quality,
      solver: cal.solver,
      samplesUsed: cal.samplesUsed,
      coverage: cal.coverage,
    };
    this.state.calibration = cal.quality;
    this.state.calibrationVersion++;
    // What looked disturbed was measured through the old calibration: neither the verdict nor
    // the doubt it left carries over (a field still disturbed is judged afresh at once).
    restartFieldHistory(this.interference);
    this.carriedDeg = 0;
  }

  /**
   * Magnetometer reading, µT, device frame, as the browser reports it. Produces a new heading
   * when gravity is known; returns whether it did.
   */
  magnetometer(tMs: number, x: number, y: number, z: number): boolean {
    const st = this.state;
    const why = checkVector(tMs, this.lastMagTMs, x, y, z, this.settings.readings.maxFieldUt, this.settings.readings.clockResetMs);
    if (why) return this.skip('magnetometer', why);
    if (tMs < this.lastMagTMs) this.clockReset();
    // A real magnetometer has noise: bit-identical readings for seconds mean it is frozen.
    if (x === this.lastRawMag[0] && y === this.lastRawMag[1] && z === this.lastRawMag[2]) {
      if (tMs - this.sameMagSinceTMs > this.settings.readings.frozenAfterMs) {
        this.lastMagTMs = tMs;
        this.skip('magnetometer', 'frozen');
        return this.noHeading('frozen-magnetometer');
      }
    } else {
      this.lastRawMag[0] = x; this.lastRawMag[1] = y; this.lastRawMag[2] = z;
      this.sameMagSinceTMs = tMs;
    }
    this.lastMagTMs = tMs;
    st.tMs = tMs;
    const cal = this.calibrator;
    if (cal && this.haveGravity) {
      const g = this.gravity;
      if (cal.add(tMs, x, y, z, g[0], g[1], g[2])) {
        st.calibrationSamples = cal.buffer.size;
        st.calibrationCoverage = cal.buffer.coverage();
      }
      if (cal.due(tMs)) {
        const changed = cal.step(tMs, st.field ? st.field.totalIntensityNt / 1000 : null);
        st.calibrationRefusal = cal.lastRefusal?.reason ?? null;
        if (changed && cal.current) this.useCalibration(toCalibration(cal.current));
      }
    }
    const m = this.magCal;
    m[0] = x; m[1] = y; m[2] = z;
    applyCalibration(m, m, this.calibration);
    if (!this.haveGravity) return this.noHeading('no-accelerometer');
    if (tMs - this.gravityTMs > this.settings.maxGravityAgeMs) return this.noHeading('stale-accelerometer');

    const fuse = this.settings.gyroFusion && tMs - this.lastGyroTMs <= this.settings.maxGyroAgeMs;
    if (!fuse && st.fused) { st.fused = false; resetAttitude(this.attitude); resetHeadingFilter(this.filter); }
    const att = this.attitude;
    if (fuse && !att.ready) {
      const g = this.gravity;
      if (initAttitude(att, g[0], g[1], g[2], m[0], m[1], m[2])) forgetHeadingVerification(this.interference);
    }
    // The field as measured: strength, dip, horizontal part. With the fused attitude "up" comes
    // from it, which walking does not shake the way it shakes the accelerometer.
    let up: Float64Array = this.gravity;
    if (fuse && att.ready) { attitudeUpNorth(att, this.upDevice, this.northDevice); up = this.upDevice; }
    this.tiltFn(this.tilt, m, up, st.axis, st.screenAngleDeg, this.settings.tilt);
    st.fieldUt = this.tilt.fieldUt;
    st.dipDeg = this.tilt.dipDeg;
    const f = st.field;
    const expectedUt = this.expectedFieldUt();
    const innovation = fuse ? magInnovationDeg(att, m[0], m[1], m[2]) : null;
    this.lastInnovationDeg = innovation ?? 0;
    // A fresh attitude's tilt is still settling (the accelerometer's pull takes a few seconds):
    // agreement then proves nothing, so the heading is verified only after 10 s.
    const settled = att.ready && tMs - att.readySinceTMs > 10_000;
    st.disturbed = judgeInterference(this.interference, tMs, st.fieldUt, st.dipDeg, expectedUt, f ? f.inclinationDeg : null, fuse && att.ready, innovation, settled);
    st.disturbedReason = this.interference.reason;
    let ok: boolean;
    if (fuse) {
      // Distrusted field: the gyroscope alone carries the heading until the field is clean again,
      // and then the usual slow pull brings it back without a jump.
      const whole = !st.disturbed && takesHeadingWhole(this.interference);
      magUpdate(att, tMs, m[0], m[1], m[2], st.disturbed ? null : innovation, whole);
      // A heading set from a clean field carries nothing from the disturbance before it.
      if (whole) this.carriedDeg = 0;
      ok = att.ready && this.fusedHeading(tMs);
      st.fused = ok;
    } else if (st.disturbed && st.magneticHeadingDeg !== null) {
      // No gyroscope: hold the last good heading rather than follow a field that lies.
      ok = true;
    } else {
      ok = this.tiltToHeading(this.tilt, tMs, m, this.gravity, 'magnetometer', true);
    }
    if (!ok) return false;
    if (!st.disturbed) this.lastCleanTMs = tMs;
    st.accuracyDeg = this.estimateAccuracyDeg(this.tilt, tMs);
    this.refreshTrueHeading();
    return true;
  }

  /** The heading of the reference direction from the fused attitude (no heading filter: the fusion is the filter). */
  private fusedHeading(tMs: number): boolean {
    attitudeUpNorth(this.attitude, this.upDevice, this.northDevice);
    return this.tiltToHeading(this.fusedTilt, tMs, this.northDevice, this.upDevice, 'magnetometer', false);
  }

  /**
   * An attitude the operating system has fused, as a device→ENU quaternion [x, y, z, w]
   * referenced to magnetic north (AbsoluteOrientationSensor with `referenceFrame: 'device'`).
   */
  orientationQuaternion(tMs: number, qx: number, qy: number, qz: number, qw: number, source: FusedSource): boolean {
    if (!Number.isFinite(tMs)) return this.skip('orientation', 'non-finite');
    if (tMs < this.lastOrientationTMs) return this.skip('orientation', 'time-backwards');
    if (!quaternionUpNorth(this.upDevice, this.northDevice, qx, qy, qz, qw)) return this.skip('orientation', 'out-of-range');
    return this.useFused(tMs, source);
  }

  /** `deviceorientationabsolute` angles, degrees (W3C DeviceOrientation: Z-X'-Y'' device→ENU). */
  orientationAngles(tMs: number, alphaDeg: number, betaDeg: number, gammaDeg: number): boolean {
    if (!Number.isFinite(tMs)) return this.skip('orientation', 'non-finite');
    if (tMs < this.lastOrientationTMs) return this.skip('orientation', 'time-backwards');
    const q = this.quat;
    if (!deviceOrientationQuaternion(q, alphaDeg, betaDeg, gammaDeg)) return this.skip('orientation', 'non-finite');
    quaternionUpNorth(this.upDevice, this.northDevice, q[0], q[1], q[2], q[3]);
    return this.useFused(tMs, 'deviceorientationabsolute');
  }

  /**
   * iOS: `webkitCompassHeading` (magnetic, degrees clockwise, of the device's top edge) and
   * `webkitCompassAccuracy` (± degrees; negative means iOS's compass is not calibrated).
   * The screen's top is the top edge turned by the screen angle (frames.ts), so the angle is added.
   */
  compassHeading(tMs: number, headingOfTopDeg: number, accuracyDeg: number): boolean {
    const st = this.state;
    if (!Number.isFinite(tMs) || !Number.isFinite(headingOfTopDeg)) return this.skip('orientation', 'non-finite');
    if (tMs < this.lastOrientationTMs) return this.skip('orientation', 'time-backwards');
    this.lastOrientationTMs = tMs;
    st.tMs = tMs;
    if (this.compassSource !== 'webkit') resetHeadingFilter(this.filter);
    this.compassSource = 'webkit';
    st.source = 'webkit';
    if (!(accuracyDeg >= 0)) return this.noHeading('os-uncalibrated');
    st.axis = 'screen-up';
    st.magneticHeadingDeg = updateHeadingFilter(this.filter, tMs, wrap360(headingOfTopDeg + st.screenAngleDeg));
    st.noHeadingReason = null;
    st.disturbed = false;
    st.accuracyDeg = Math.min(180, accuracyDeg);
    this.refreshTrueHeading();
    return true;
  }

  private useFused(tMs: number, source: FusedSource): boolean {
    const st = this.state;
    this.lastOrientationTMs = tMs;
    st.tMs = tMs;
    if (!this.tiltToHeading(this.tilt, tMs, this.northDevice, this.upDevice, source, true)) return false;
    // The OS neither tells its fused heading's error nor shows the field, so say nothing
    // rather than guess: no accuracy, and no interference verdict.
    st.fieldUt = 0;
    st.dipDeg = 0;
    st.disturbed = false;
    st.accuracyDeg = null;
    this.refreshTrueHeading();
    return true;
  }

  /**
   * The shared tail of every attitude source: the axis choice, the tilt-compensated heading of
   * the reference direction, and the filter. `m` and `a` are device-frame field and up vectors.
   */
  private tiltToHeading(out: TiltResult, tMs: number, m: Float64Array, a: Float64Array, source: HeadingSource, filter: boolean): boolean {
    const st = this.state;
    if (this.compassSource !== source) {
      // A new source may disagree with the old one by a few degrees: start the filter afresh.
      resetHeadingFilter(this.filter);
      this.innovationVarDeg2 = 0;
      this.compassSource = source;
    }
    st.source = source;
    // Choose the axis from the tilt first (tiltDeg does not depend on the axis).
    this.tiltFn(out, m, a, st.axis, st.screenAngleDeg, this.settings.tilt);
    const axis = updateAxisSelect(this.axisSelect, out.tiltDeg);
    if (axis !== st.axis) {
      st.axis = axis;
      this.tiltFn(out, m, a, axis, st.screenAngleDeg, this.settings.tilt);
    }
    const r = out;
    st.tiltDeg = r.tiltDeg;
    if (!r.valid) {
      return this.noHeading(r.horizontalShare < this.settings.tilt.minHorizontalShare ? 'vertical-axis' : 'field-parallel-to-gravity');
    }
    const prev = st.magneticHeadingDeg;
    const filtered = filter ? updateHeadingFilter(this.filter, tMs, r.headingDeg) : r.headingDeg;
    if (prev !== null && filter) {
      let d = r.headingDeg - filtered;
      d = d > 180 ? d - 360 : d < -180 ? d + 360 : d;
      this.innovationVarDeg2 += 0.05 * (d * d - this.innovationVarDeg2);
    }
    st.magneticHeadingDeg = filtered;
    st.noHeadingReason = null;
    return true;
  }

  /** The field strength expected here: the WMM's at the position, else the calibration's fit, else unknown, µT. */
  private expectedFieldUt(): number | null {
    const f = this.state.field;
    return f ? f.totalIntensityNt / 1000 : this.calibration.quality !== 'none' ? this.calibration.fieldStrengthUt : null;
  }

  /**
   * A first estimate of the heading error, degrees: the residual hard iron against the
   * horizontal field (asin(e/H)), the measured noise after filtering, and the loss of
   * resolution as the reference direction nears vertical.
   */
  private estimateAccuracyDeg(r: TiltResult, tMs: number): number {
    const st = this.state;
    const a = this.settings.accuracy;
    const cal = this.calibration;
    const h = Math.max(r.horizontalFieldUt, 1e-3);
    // The calibration's residual, as a hard-iron error in the horizontal field.
    const residualUt = cal.quality === 'none' ? this.settings.uncalibratedResidualUt : Math.max(0.3, (cal.fitErrorPercent / 100) * cal.fieldStrengthUt);
    const calDeg = asinDeg(residualUt, h);
    // A field whose strength is not the expected one is bent by something nearby; part of that
    // bends its direction too.
    const expectedUt = this.expectedFieldUt();
    const mismatchDeg = expectedUt === null ? 0 : a.mismatchShare * asinDeg(Math.abs(st.fieldUt - expectedUt), h);
    // So is a field whose dip is not the WMM's: bent by Δdip in the vertical plane, and a bend of
    // that size across the horizontal turns the heading by Δdip·B/H = Δdip / cos(dip).
    const dipMismatchDeg = st.field === null ? 0
      : (a.mismatchShare * Math.abs(st.dipDeg - st.field.inclinationDeg)) / Math.max(0.2, Math.cos(st.dipDeg * RAD_PER_DEG));
    let motionDeg = 0, noiseDeg = 0;
    if (!st.fused) {
      // Without a gyroscope, shaking tilts the accelerometer's "up", and a tilt error becomes a
      // heading error through the dip (×tan(dip)); plus the scatter the filter measured.
      const tiltErr = Math.atan(Math.sqrt(this.shakeVar) / 9.80665);
      motionDeg = (a.shakeShare * tiltErr * Math.tan(Math.min(80, Math.abs(st.dipDeg)) * RAD_PER_DEG)) / RAD_PER_DEG;
      noiseDeg = Math.sqrt(this.innovationVarDeg2) * 0.3;
    }
    let acc = Math.sqrt(calDeg ** 2 + mismatchDeg ** 2 + dipMismatchDeg ** 2 + motionDeg ** 2 + noiseDeg ** 2 + a.floorDeg ** 2) / Math.max(r.horizontalShare, 0.1);
    if (st.disturbed) {
      // Held (or carried by the gyroscope) since the field was last clean: the longer, the less sure.
      const heldS = Math.max(0, (tMs - this.lastCleanTMs) / 1000);
      acc += (st.fused ? a.heldGrowthFusedDegS : a.heldGrowthDegS) * heldS + a.disturbedDeg;
      this.carriedDeg = Math.min(180, acc);
    } else {
      // With a gyroscope the fused heading returns to the field slowly (the heading time
      // constant), and so does the doubt: what built up while the field was distrusted fades at
      // the same pace. Without one the heading follows the field at once, but the field just
      // after a disturbance is often still bent below the gates, which are wide without a
      // gyroscope (the disturbed Nexus 5 walk: 7-18° errors in the seconds after one), so the
      // doubt fades too, not at once.
      const dtS = Math.max(0, (tMs - this.carriedTMs) / 1000);
      this.carriedDeg *= Math.exp(-dtS / (st.fused ? this.attitude.settings.headingTimeConstantS : a.afterDisturbanceS));
      acc = Math.max(acc, this.carriedDeg);
    }
    this.carriedTMs = tMs;
    // Field and gyroscope disagreeing by x means one of them is off by about that much.
    if (st.fused) acc = Math.max(acc, a.innovationShare * Math.abs(this.lastInnovationDeg));
    return Math.min(180, acc);
  }

  private refreshDeclination(): void {
    const st = this.state;
    if (this.manualDeclinationDeg !== null) {
      st.declinationDeg = this.manualDeclinationDeg;
      st.declinationSource = 'manual';
    } else if (st.field) {
      st.declinationDeg = st.field.declinationDeg;
      st.declinationSource = 'wmm';
    } else {
      st.declinationDeg = null;
      st.declinationSource = 'none';
    }
    this.refreshTrueHeading();
  }

  /**
   * The GNSS course's velocity (m/s, degrees from true north; NaN when the receiver gives none).
   * Replay feeds it from the trace's geolocation rows, the page from `watchPosition`.
   */
  course(tMs: number, speedMps: number, courseDeg: number): boolean {
    if (!updateCourse(this.courseState, tMs, speedMps, courseDeg)) return this.skip('position', 'bad-position');
    this.refreshTrueHeading();
    return true;
  }

  private refreshTrueHeading(): void {
    const st = this.state;
    st.headingDeg = st.magneticHeadingDeg === null || st.declinationDeg === null ? null : wrap360(st.magneticHeadingDeg + st.declinationDeg);
    const course = reliableCourseDeg(this.courseState, st.tMs);
    st.gnssCourseDeg = course;
    st.gnssSpeedMps = course === null ? null : this.courseState.speedMps;
    st.courseDifferenceDeg = course === null || st.headingDeg === null || st.source === 'gnss' ? null : wrap180(st.headingDeg - course);
    if (course !== null && this.settings.courseMode === 'vehicle') {
      // In a vehicle the course is the heading: the compass inside a car is not to be believed.
      st.source = 'gnss';
      st.headingDeg = course;
      st.magneticHeadingDeg = st.declinationDeg === null ? null : wrap360(course - st.declinationDeg);
      st.accuracyDeg = courseAccuracyDeg(this.courseState.speedMps);
      st.noHeadingReason = null;
    } else if (st.source === 'gnss') {
      st.source = this.compassSource;
    }
  }

  /** A stream's clock went back far: start every stream's clock and the filters afresh. */
  private clockReset(): void {
    this.state.clockResets++;
    this.gravityTMs = -Infinity;
    this.haveGravity = false;
    this.lastMagTMs = -Infinity;
    this.lastGyroTMs = -Infinity;
    this.lastOrientationTMs = -Infinity;
    this.sameMagSinceTMs = -Infinity;
    resetHeadingFilter(this.filter);
    resetAttitude(this.attitude);
    this.state.fused = false;
  }

  private noHeading(reason: NonNullable<EngineState['noHeadingReason']>): boolean {
    // No heading is better than a stale or ill-conditioned one: a reference direction that
    // points at the sky has no heading at all, and an old tilt gives a wrong one.
    const st = this.state;
    st.noHeadingReason = reason;
    st.magneticHeadingDeg = null;
    st.headingDeg = null;
    st.accuracyDeg = null;
    resetHeadingFilter(this.filter);
    return false;
  }

  private skip(stream: keyof SkipCounts, reason: SkipReason | 'bad-position' | 'bad-angle'): false {
    this.state.skipped[stream]++;
    this.state.lastSkip = { stream, reason };
    return false;
  }
}
