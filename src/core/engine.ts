/**
 * The compass engine: composition only. Takes readings one at a time, in time order, and keeps
 * the state to draw. The Web Worker hosts one; `compass replay` hosts one; both feed it the same
 * way (src/core/replay.ts shows the order).
 *
 * A magnetometer reading goes: edge checks (reading-check.ts) → calibration (background fit,
 * calibration/) → the field judged against the place the phone is in (interference.ts) → with
 * a gyroscope, a heading measurement of the attitude filter (attitude.ts), re-processed without
 * the field when a disturbance begins (rewind.ts); without one, the tilt compass (tilt.ts on
 * gravity.ts) and the heading filter → the reference direction's heading (axis-select.ts,
 * frames.ts) → the stated accuracy (accuracy.ts) → true north (declination.ts).
 *
 * Per reading it allocates nothing, never throws and never yields NaN: a reading it cannot use
 * is skipped and counted in `state.skipped`, with the last reason in `state.lastSkip`.
 */
import { type AccuracyInputs, type AccuracyState, asinDeg, createAccuracy, createAccuracyInputs, dropCarriedDoubt, updateAccuracy } from './accuracy';
import { DEG_PER_RAD, RAD_PER_DEG, wrap180, wrap360 } from './angles';
import {
  type AttitudeState, type HeadingInnovation, attitudeUpNorth, createAttitude, createHeadingInnovation, gyroUpdate, headingInnovation,
  headingSdRad, headingUpdate, initAttitude, loosenHeading, resetAttitude, tiltResidual, tiltSdRad, tiltUpdate, zeroRateUpdate,
} from './attitude';
import { type AxisSelectState, createAxisSelect, updateAxisSelect } from './axis-select';
import { Calibrator, toCalibration } from './calibration/calibrator';
import { type MagCalibration, applyCalibration, copyCalibration, createIdentityCalibration } from './calibration/model';
import { type CourseState, courseAccuracyDeg, createCourse, reliableCourseDeg, updateCourse } from './course';
import type { MagneticModel } from './declination';
import {
  type EngineSettings, type EngineState, type FusedSource, type HeadingSource, type NoHeadingReason, type PlatformFusionSettings,
  type PlatformSource, type SkipCounts, createEngineState, defaultEngineSettings, defaultPlatformFusionSettings,
} from './engine-state';
import { isScreenAngle } from './frames';
import { type DirectionSpread, type GravityState, G, createDirectionSpread, createGravity, directionScatterRad, gravitySettling, resetGravity, shakeTiltRad, updateDirectionSpread, updateGravity } from './gravity';
import { type HeadingFilterState, createHeadingFilter, resetHeadingFilter, updateHeadingFilter } from './heading-filter';
import {
  type FieldReading, type InterferenceState, createFieldReading, createInterference, forgetHeadingVerification, judgeInterference,
  restartFieldHistory,
} from './interference';
import { type PlatformJudgeState, createPlatformJudge, judgePlatform, resetPlatformJudge } from './platform-judge';
import { deviceOrientationQuaternion, northOfTopHeading, quaternionUpNorth } from './orientation';
import { type FrozenCheck, type SkipReason, checkVector, createFrozenCheck, isFrozen, resetFrozenCheck } from './reading-check';
import { type RewindState, clearRewind, createRewind, noteGyro, noteTilt, rewindAttitude, snapshotAttitude } from './rewind';
import { type StillnessState, createStillness, isStill, noteAccelForStillness, noteFieldForStillness, noteGyroForStillness, resetStillness } from './stillness';
import { type TiltResult, createTiltResult, tiltHeadingEuler, tiltHeadingVector } from './tilt';

export * from './engine-state';

/**
 * How many readings, `dtS` apart, an error persisting for `correlationS` spans: a measurement's
 * variance is multiplied by this, so that a correlated error counts once per correlation time,
 * whatever the sensor's rate.
 */
function correlatedReadings(correlationS: number, dtS: number): number {
  return dtS > 0 && dtS < correlationS ? correlationS / dtS : 1;
}

/** How a heading of the reference direction is made: through the heading filter (the tilt compass, the OS's compasses alone) or not (the fusion is the filter); `settling`: gravity is still catching up with a new pose. */
interface HeadingOptions { filter: boolean; settling: boolean }
const FILTERED: HeadingOptions = { filter: true, settling: false };
const NO_FILTER: HeadingOptions = { filter: false, settling: false };

/** A heading too uncertain to draw is the vertical axis's fault when the reference direction's horizontal share is below this (the camera near straight down). */
const VERTICAL_SHARE = 0.3;

/** The tilt compass's scatter (raw against filtered) is a running mean over about 1/this readings. */
const SCATTER_PER_READING = 0.05;

/** A fresh attitude's tilt is still settling for this long: agreement then verifies nothing, ms. */
const VERIFIABLE_AFTER_MS = 10_000;

/** Between heading measurements the gyroscope turns the drawn heading, for up to this many of its age limits. */
const MEASUREMENT_GAP_GYRO_AGES = 4;

/** The time constant of the platform heading's scatter, s. */
const PLATFORM_SCATTER_S = 10;

/** The fused attitude starts only when the accelerometer is within this of the pose estimate, rad (20°). */
const START_LAG_RAD = 20 * RAD_PER_DEG;

/** The tilt error below which the dip may teach the local field, rad (2°). */
const TRUSTED_TILT_RAD = 2 * RAD_PER_DEG;

/** The dip's slack is this many σ of the tilt the dip is measured against (a 3σ gate, as the others). */
const DIP_SLACK_SIGMAS = 3;
/** While gravity settles, dip slack per degree of its lag: a tilt error moves the measured dip by up to itself; twice that leaves a margin (chosen on the hold scenarios, issue #13). */
const DIP_SLACK_PER_LAG = 2;
/** A settling gravity is credited at least this much lag, degrees (chosen on the hold scenarios, issue #13). */
const MIN_SETTLING_LAG_DEG = 5;
/** The least hard-iron error a calibration is credited with, µT, however small its fit error. */
const MIN_RESIDUAL_UT = 0.3;

/** The time constant, s, of the share of readings whose strength is off the local field (magnetNear). */
const OFF_SHARE_TAU_S = 30;
/** Off that share of the time, the calibration is what is wrong, not a magnet (magnetNear). */
const OFF_SHARE_NEW_CASE = 0.6;

export class CompassEngine {
  readonly settings: EngineSettings;
  readonly state: EngineState = createEngineState();
  calibration: MagCalibration = createIdentityCalibration();
  /** The background calibrator (null when turned off). */
  readonly calibrator: Calibrator | null;

  private readonly model: MagneticModel | null;
  private readonly filter: HeadingFilterState;
  private readonly axisSelect: AxisSelectState;
  private readonly tilt: TiltResult = createTiltResult();
  private readonly tiltFn: typeof tiltHeadingVector;
  private readonly fusedTilt: TiltResult = createTiltResult();
  private readonly gravity: GravityState;
  private readonly attitude: AttitudeState;
  private readonly rewind: RewindState;
  private readonly innovation: HeadingInnovation = createHeadingInnovation();
  private readonly interference: InterferenceState;
  /** The platform's heading judged against the gyroscope (the default paths). */
  private readonly platformJudge: PlatformJudgeState;
  private readonly platform: PlatformFusionSettings;
  private readonly reading: FieldReading = createFieldReading();
  private readonly accuracy: AccuracyState;
  private readonly accuracyIn: AccuracyInputs = createAccuracyInputs();
  private readonly courseState: CourseState;
  private readonly frozen: FrozenCheck = createFrozenCheck();
  private readonly stillness: StillnessState;
  /** The source the heading filter was last fed from (the shown source may be `gnss`). */
  private compassSource: HeadingSource = 'none';
  private readonly magCal = new Float64Array(3);
  private readonly residual = new Float64Array(2);
  private readonly spread: DirectionSpread = createDirectionSpread();
  private lastMagTMs = -Infinity;
  private lastAccelTMs = -Infinity;
  private lastGyroTMs = -Infinity;
  private lastOrientationTMs = -Infinity;
  /** The last heading measurement the fusion took (a field or a platform heading), ms. */
  private lastMeasurementTMs = -Infinity;
  /** The platform heading's recent mean square scatter about the gyroscope-carried heading, deg² (NaN until known). */
  private platformScatterVarDeg2 = NaN;
  /** The source the fused attitude's heading is drawn as. */
  private fusedSource: HeadingSource = 'magnetometer';
  /**
   * Whether the heading has been set by a field judged clean: with a gyroscope, since the attitude
   * started; without one, the heading shown (only such a heading is held).
   */
  private headingConfirmed = false;
  /** Without a gyroscope: a clean field has been seen since the stream started. */
  private cleanFieldSeen = false;
  private prevMagTMs = -Infinity;
  /** Share of recent readings whose strength was off the local field (for `magnetNear`), and when last noted. */
  private offShare = 0;
  private offShareTMs = -Infinity;
  /** When the field last set a heading found wrong, ms: a re-processing never goes back beyond it. */
  private realignedTMs = -Infinity;
  private readonly upDevice = new Float64Array(3);
  private readonly northDevice = new Float64Array(3);
  private readonly quat = new Float64Array(4);
  private manualDeclinationDeg: number | null = null;
  /** Running mean of the squared innovation (raw − filtered heading), deg²: the tilt compass's scatter. */
  private innovationVarDeg2 = 0;

  constructor(settings: Partial<EngineSettings> = {}, model: MagneticModel | null = null) {
    this.settings = { ...defaultEngineSettings, ...settings };
    this.model = model;
    this.filter = createHeadingFilter(this.settings.filter);
    this.axisSelect = createAxisSelect(this.settings.axisMode, this.settings.axis);
    this.tiltFn = this.settings.formulation === 'euler' ? tiltHeadingEuler : tiltHeadingVector;
    this.calibrator = this.settings.backgroundCalibration ? new Calibrator(this.settings.calibrator) : null;
    this.gravity = createGravity(this.settings.gravity);
    this.attitude = createAttitude(this.settings.attitude);
    this.rewind = createRewind(this.settings.rewind, this.attitude);
    this.courseState = createCourse(this.settings.course);
    this.interference = createInterference(this.settings.interference, this.settings.interferenceWithoutGyro);
    this.platformJudge = createPlatformJudge(this.settings.platformJudge);
    this.platform = { ...defaultPlatformFusionSettings, ...this.settings.platform };
    this.accuracy = createAccuracy(this.settings.accuracy);
    this.stillness = createStillness(this.settings.stillness);
    this.state.axis = this.axisSelect.axis;
  }

  /** Accelerometer reading: specific force in m/s², device frame (flat and still: z ≈ +9.81). */
  accelerometer(tMs: number, x: number, y: number, z: number): boolean {
    const gr = this.gravity;
    const why = checkVector(tMs, gr.lastTMs, x, y, z, this.settings.readings.maxAccelMs2, this.settings.readings.clockResetMs);
    if (why) return this.skip('accelerometer', why);
    if (tMs < gr.lastTMs) this.clockReset();
    updateGravity(gr, tMs, x, y, z);
    noteAccelForStillness(this.stillness, tMs, x, y, z);
    this.state.discounted.accelerometer = gr.discounted;
    if (this.settings.gyroFusion && this.attitude.ready && tiltResidual(this.attitude, x, y, z, this.residual)) {
      // The accelerometer's direction noise: its scatter about its own mean, and the share of g
      // the shaking leaves (whichever is more), stretched for errors that persist over many
      // readings (a step lasts half a second: at 200 Hz that is 100 readings, not 100 independent ones).
      const a = this.settings.accelDirection;
      const spread = updateDirectionSpread(this.spread, tMs, this.residual[0], this.residual[1]);
      const dtS = (tMs - this.lastAccelTMs) / 1000;
      const perReading = Math.max(a.floorRad, a.spreadShare * spread, a.shakeShare * shakeTiltRad(gr));
      const sigmaRad = perReading * Math.sqrt(correlatedReadings(a.correlationS, dtS));
      tiltUpdate(this.attitude, tMs, x, y, z, sigmaRad);
      noteTilt(this.rewind, tMs, x, y, z, sigmaRad);
    }
    this.lastAccelTMs = tMs;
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
    noteGyro(this.rewind, tMs, x, y, z);
    noteGyroForStillness(this.stillness, tMs, x, y, z);
    // Lying still, the gyroscope reads its own bias.
    if (isStill(this.stillness, tMs)) zeroRateUpdate(this.attitude, x, y, z, this.settings.zeroRateSdRadS);
    // Between magnetometer readings (Chrome's come at 10 Hz) the heading turns with the gyroscope.
    const st = this.state;
    if (st.fused && this.attitude.ready && st.magneticHeadingDeg !== null && tMs - this.lastMeasurementTMs < this.settings.maxGyroAgeMs * MEASUREMENT_GAP_GYRO_AGES) {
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
    const wasNone = this.calibration.quality === 'none';
    this.calibration = copyCalibration(cal);
    this.state.calibration = cal.quality;
    this.state.calibrationVersion++;
    // What looked disturbed was measured through the old calibration: neither the verdict nor
    // the doubt it left carries over (a field still disturbed is judged afresh at once).
    restartFieldHistory(this.interference, wasNone);
    dropCarriedDoubt(this.accuracy);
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
    this.lastMagTMs = tMs;
    if (isFrozen(this.frozen, tMs, x, y, z, this.settings.readings.frozenAfterMs)) {
      this.skip('magnetometer', 'frozen');
      return this.noHeading('frozen-magnetometer');
    }
    st.tMs = tMs;
    const gr = this.gravity;
    const m = this.magCal;
    m[0] = x; m[1] = y; m[2] = z;
    applyCalibration(m, m, this.calibration);
    if (!gr.have) { this.calibrate(tMs, x, y, z); return this.noHeading('no-accelerometer'); }
    if (tMs - gr.lastTMs > this.settings.maxGravityAgeMs) return this.noHeading('stale-accelerometer');

    // A fused attitude starts only from a pose gravity has nearly caught up with (right after a
    // tumble it is tens of degrees behind, and a wrong tilt takes the filter many seconds to
    // unlearn); until then the tilt compass answers.
    const fuse = this.gyroNow(tMs, 'magnetometer') && (this.attitude.ready || gr.lagRad < START_LAG_RAD);
    const ok = fuse ? this.fusedMagnetometer(tMs, m) : this.tiltCompassMagnetometer(tMs, m);
    // A field whose strength is not the local one's is a magnet's, not the phone's: it teaches the
    // calibration nothing. Without a calibration, or a local field (none seeded yet, or one so wrong
    // that no field looks like the Earth's), every reading is the calibration's to learn from; and a
    // dip that looks wrong may be the tilt's fault (a tumbled phone without a gyroscope), not the field's.
    if (!this.magnetNear(tMs)) this.calibrate(tMs, x, y, z);
    if (!ok) return false;
    this.refreshTrueHeading();
    return true;
  }

  /**
   * Whether the gyroscope is fused for this heading measurement: it has read lately, and the
   * attitude is this source's (another source's attitude, or one left from before the gyroscope
   * stopped, starts afresh).
   */
  private gyroNow(tMs: number, source: HeadingSource): boolean {
    const st = this.state;
    const fuse = this.settings.gyroFusion && tMs - this.lastGyroTMs <= this.settings.maxGyroAgeMs;
    if ((!fuse || this.fusedSource !== source) && (st.fused || this.attitude.ready)) {
      st.fused = false;
      resetAttitude(this.attitude);
      clearRewind(this.rewind);
      resetHeadingFilter(this.filter);
    }
    this.fusedSource = source;
    if (fuse) this.lastMeasurementTMs = tMs;
    return fuse;
  }

  /**
   * Whether this reading's field is likely a magnet's: with a calibration in use and a local
   * field known, a strength further from it than `calibrationSampleShare` (stricter than the
   * interference gate: one reading in a magnet's field can pass that by chance and would bend the
   * next fit), a flagged jump, or without a gyroscope a flagged field while gravity is still
   * settling (the dip of a magnet carried with a tumbling phone gives it away, but only against a
   * gravity that has caught up). Unless the strength has been off for most of the last half
   * minute (OFF_SHARE_NEW_CASE over OFF_SHARE_TAU_S): then the calibration itself is what is wrong
   * (a new case), and the samples are needed.
   */
  private magnetNear(tMs: number): boolean {
    const it = this.interference, st = this.state;
    if (this.calibration.quality === 'none' || !Number.isFinite(it.localFieldUt)) return false;
    const off = Math.abs(st.fieldUt - it.localFieldUt) > this.settings.calibrationSampleShare * it.localFieldUt;
    const dtS = Math.max(0, Math.min(1, (tMs - this.offShareTMs) / 1000));
    this.offShareTMs = tMs;
    this.offShare += (1 - Math.exp(-dtS / OFF_SHARE_TAU_S)) * ((off ? 1 : 0) - this.offShare);
    if (this.offShare > OFF_SHARE_NEW_CASE) return false;
    return off || (it.fieldDisturbed && (it.fieldReason === 'sudden-change' || (!st.fused && gravitySettling(this.gravity, tMs))));
  }

  /** Offers a raw reading to the background calibration, and solves when that is due. */
  private calibrate(tMs: number, x: number, y: number, z: number): void {
    const cal = this.calibrator, st = this.state, gr = this.gravity;
    if (!cal || !gr.have) return;
    const g = gr.g;
    if (cal.add(tMs, x, y, z, g[0], g[1], g[2])) {
      st.calibrationSamples = cal.buffer.size;
      st.calibrationCoverage = cal.buffer.coverage();
    }
    if (cal.due(tMs)) {
      const changed = cal.step(tMs, st.field ? st.field.totalIntensityUt : null);
      st.calibrationRefusal = cal.lastRefusal?.reason ?? null;
      if (changed && cal.current) this.useCalibration(toCalibration(cal.current));
    }
  }

  /** The field as a heading measurement of the gyroscope-fused attitude. */
  private fusedMagnetometer(tMs: number, m: Float64Array): boolean {
    const st = this.state, att = this.attitude, s = this.settings;
    if (!att.ready) {
      // Up from the estimate that follows a new pose (the plain one lags seconds behind a tumble).
      const g = this.gravity.pose;
      if (!initAttitude(att, tMs, g[0], g[1], g[2], m[0], m[1], m[2])) return this.noHeading('field-parallel-to-gravity');
      forgetHeadingVerification(this.interference);
      clearRewind(this.rewind);
      this.headingConfirmed = false;
    }
    // Strength, dip and the horizontal field, measured against the fused attitude's "up", which
    // walking does not shake the way it shakes the accelerometer.
    attitudeUpNorth(att, this.upDevice, this.northDevice);
    noteFieldForStillness(this.stillness, tMs, m[0], m[1], m[2], this.upDevice[0], this.upDevice[1], this.upDevice[2]);
    this.tiltFn(this.tilt, m, this.upDevice, st.axis, st.screenAngleDeg, s.tilt);
    st.fieldUt = this.tilt.fieldUt;
    st.dipDeg = this.tilt.dipDeg;
    const inn = this.innovation;
    const have = headingInnovation(att, m[0], m[1], m[2], inn);
    // The field's heading noise: its own (white) noise across the horizontal field, and the floor
    // for what the model leaves out (a calibration residual, the building's own field), which
    // persists over many readings and so counts as fewer of them.
    const dtS = Math.min(1, (tMs - this.prevMagTMs) / 1000);
    this.prevMagTMs = tMs;
    const whiteRad = Math.asin(Math.min(1, s.magnetometerNoiseUt / Math.max(this.tilt.horizontalFieldUt, 1e-3)));
    const floorRad = s.headingNoiseFloorDeg * RAD_PER_DEG;
    const sigmaRad = Math.sqrt(whiteRad * whiteRad + floorRad * floorRad * correlatedReadings(s.headingNoiseCorrelationS, dtS));
    const tiltSdDeg = tiltSdRad(att) * DEG_PER_RAD;
    const r = this.fieldReading(tMs, DIP_SLACK_SIGMAS * tiltSdDeg, tiltSdRad(att) < TRUSTED_TILT_RAD);
    r.gyro = true;
    // The gate judges one reading against how far one reading strays (not against the stretched
    // noise the gain uses for errors that persist): a bend that comes and goes is what it must catch.
    const gateRad = Math.sqrt(whiteRad * whiteRad + (s.innovationGateFloorDeg * RAD_PER_DEG) ** 2);
    r.innovationSigmas = have ? Math.abs(inn.innovationRad) / Math.sqrt(inn.predictedVarRad2 + gateRad * gateRad) : NaN;
    r.innovationDeg = have ? inn.innovationRad * DEG_PER_RAD : NaN;
    r.headingSdDeg = headingSdRad(att) * DEG_PER_RAD;
    // A fresh attitude's tilt is still settling: agreement then proves nothing.
    r.verifiable = tMs - att.readySinceTMs > VERIFIABLE_AFTER_MS;
    const it = this.interference;
    st.disturbed = judgeInterference(it, r);
    st.disturbedReason = it.reason;
    this.noteLocalField();
    // A disturbance noticed now was already bending the field for a while: take it out.
    // Not back beyond a realignment, though: that was the field putting a wrong heading right.
    if (it.onset && rewindAttitude(this.rewind, att, Math.max(tMs - s.rewindS * 1000, this.realignedTMs))) st.rewinds++;
    if (it.use && have) {
      // A heading found to be the wrong one (never confirmed, or out-argued by a clean field for
      // long enough) is set by the field: widen its uncertainty so the update takes it whole.
      if (it.realign || !this.headingConfirmed) { loosenHeading(att, tMs, Math.abs(inn.innovationRad) + sigmaRad); this.realignedTMs = tMs; }
      // The bias learns only from a heading a clean field has confirmed (before that, corrections
      // are the heading being put right, not the gyroscope drifting), and from a field that sits
      // close to the local one (one creeping away turns the heading as a drift would).
      headingUpdate(att, tMs, inn, sigmaRad, it.verified && it.steady);
      this.headingConfirmed = true;
    }
    snapshotAttitude(this.rewind, att, tMs);
    const ok = this.fusedHeading(tMs);
    st.fused = ok;
    if (!ok) return false;
    // A heading no clean field has ever set is no heading: the attitude runs on, the needle waits.
    if (!this.headingConfirmed) return this.noHeading('disturbed-field');
    const a = this.accuracyInputs(tMs, this.fusedTilt.horizontalShare);
    a.fused = true;
    a.headingSdDeg = headingSdRad(att) * DEG_PER_RAD;
    // Field and gyroscope disagreeing by x means one of them is off by about that much (unless the
    // field is known to be bent, when the gyroscope is the one believed); read after the update.
    a.innovationDeg = !st.disturbed && headingInnovation(att, m[0], m[1], m[2], inn) ? inn.innovationRad * DEG_PER_RAD : NaN;
    st.accuracyDeg = updateAccuracy(this.accuracy, a);
    // Nothing drawn rather than a needle that could be anywhere: a reference direction near the
    // vertical (an upright phone's camera looking at the floor), or a heading too long unconfirmed.
    if (st.accuracyDeg > s.maxAccuracyDeg) return this.noHeading(a.horizontalShare < VERTICAL_SHARE ? 'vertical-axis' : 'disturbed-field');
    return true;
  }

  /** No gyroscope: the tilt compass through the heading filter; a distrusted field holds the heading for a few seconds at most. */
  private tiltCompassMagnetometer(tMs: number, m: Float64Array): boolean {
    const st = this.state, s = this.settings, gr = this.gravity;
    this.tiltFn(this.tilt, m, gr.pose, st.axis, st.screenAngleDeg, s.tilt);
    st.fieldUt = this.tilt.fieldUt;
    st.dipDeg = this.tilt.dipDeg;
    const shakeDeg = shakeTiltRad(gr) * DEG_PER_RAD;
    // The dip is measured against gravity; while gravity is still catching up with a new pose, the
    // dip is the lag's as much as the field's (a pose the phone has left must not judge the field).
    const settling = gravitySettling(gr, tMs);
    const lagDeg = settling ? Math.max(gr.lagRad * DEG_PER_RAD, MIN_SETTLING_LAG_DEG) : 0;
    const r = this.fieldReading(tMs, DIP_SLACK_SIGMAS * shakeDeg + DIP_SLACK_PER_LAG * lagDeg, !settling && shakeDeg < TRUSTED_TILT_RAD * DEG_PER_RAD);
    r.gyro = false;
    r.innovationSigmas = NaN; r.innovationDeg = NaN; r.headingSdDeg = NaN; r.verifiable = false;
    const it = this.interference;
    st.disturbed = judgeInterference(it, r);
    st.disturbedReason = it.reason;
    this.noteLocalField();
    // Hold only a heading a clean field gave, and only for a few seconds: a needle that never
    // moves again, however the phone is turned, is worse than one that follows a bent field,
    // flagged. A field bent too far to follow, or one that has never been clean, gives no heading.
    const heldS = (tMs - it.sinceTMs) / 1000;
    const hold = st.disturbed && this.headingConfirmed && st.magneticHeadingDeg !== null && heldS <= s.maxHoldS;
    if (st.disturbed && !hold) {
      if (!this.cleanFieldSeen) return this.noHeading('disturbed-field');
      if (this.bendDeg() > s.maxFollowBendDeg) return this.noHeading('disturbed-field');
    }
    if (!hold) {
      if (!this.tiltToHeading(this.tilt, tMs, m, gr.pose, 'magnetometer', { filter: true, settling })) return false;
      this.headingConfirmed = !st.disturbed;
      if (!st.disturbed) this.cleanFieldSeen = true;
    }
    const a = this.accuracyInputs(tMs, this.tilt.horizontalShare);
    a.fused = false;
    a.shakeTiltRad = shakeTiltRad(gr);
    a.directionScatterRad = directionScatterRad(gr);
    a.filterNoiseDeg = Math.sqrt(this.innovationVarDeg2);
    a.heldS = hold ? heldS : 0;
    a.bendDeg = st.disturbed && !hold ? this.bendDeg() : 0;
    st.accuracyDeg = updateAccuracy(this.accuracy, a);
    return true;
  }

  /**
   * How far the field now may be bent from the local one, as a heading error, degrees. The least
   * disturbance that explains the reading is the distance from it to the local field's cone (its
   * strength and dip, any heading): d² = (|m_h| − |e_h|)² + (m_v − e_v)². A disturbance that large
   * across the horizontal field turns the heading by asin(d / H); nothing says it was not across.
   */
  private bendDeg(): number {
    const st = this.state, it = this.interference;
    if (!Number.isFinite(it.localFieldUt)) return 0;
    const dip = st.dipDeg * RAD_PER_DEG;
    const localDip = (it.localDipKnown ? it.localDipDeg : st.dipDeg) * RAD_PER_DEG;
    const mh = st.fieldUt * Math.cos(dip), mv = st.fieldUt * Math.sin(dip);
    const eh = it.localFieldUt * Math.cos(localDip), ev = it.localFieldUt * Math.sin(localDip);
    return asinDeg(Math.sqrt((mh - eh) ** 2 + (mv - ev) ** 2), Math.max(eh, 1e-3));
  }

  private fieldReading(tMs: number, dipSlackDeg: number, dipTrusted: boolean): FieldReading {
    const st = this.state, r = this.reading;
    r.tMs = tMs;
    r.fieldUt = st.fieldUt;
    r.dipDeg = st.dipDeg;
    r.dipSlackDeg = dipSlackDeg;
    r.dipTrusted = dipTrusted;
    r.modelFieldUt = st.field ? st.field.totalIntensityUt : NaN;
    r.modelDipDeg = st.field ? st.field.inclinationDeg : NaN;
    return r;
  }

  private noteLocalField(): void {
    const it = this.interference;
    this.state.localFieldUt = it.localFieldUt;
    this.state.localDipDeg = it.localDipKnown ? it.localDipDeg : NaN;
  }

  private accuracyInputs(tMs: number, horizontalShare: number): AccuracyInputs {
    const st = this.state, a = this.accuracyIn, cal = this.calibration;
    a.tMs = tMs;
    // The calibration's residual, as a hard-iron error in the horizontal field.
    a.residualUt = cal.quality === 'none' ? this.settings.uncalibratedResidualUt : Math.max(MIN_RESIDUAL_UT, (cal.fitErrorPercent / 100) * cal.fieldStrengthUt);
    a.fieldUt = st.fieldUt;
    a.horizontalFieldUt = this.tilt.horizontalFieldUt;
    a.dipDeg = st.dipDeg;
    a.localFieldUt = st.localFieldUt;
    a.localDipDeg = st.localDipDeg;
    a.modelFieldUt = st.field ? st.field.totalIntensityUt : NaN;
    a.modelDipDeg = st.field ? st.field.inclinationDeg : NaN;
    a.horizontalShare = horizontalShare;
    a.disturbed = st.disturbed;
    a.headingSdDeg = 0; a.innovationDeg = NaN; a.shakeTiltRad = 0; a.directionScatterRad = 0; a.filterNoiseDeg = 0; a.heldS = 0; a.bendDeg = 0; a.platformScatterDeg = NaN;
    const it = this.interference;
    a.localFieldSdUt = Math.sqrt(it.localFieldVarUt2);
    a.localDipSdDeg = Math.sqrt(it.localDipVarDeg2);
    return a;
  }

  /** The heading of the reference direction from the fused attitude (no heading filter: the fusion is the filter). */
  private fusedHeading(tMs: number): boolean {
    attitudeUpNorth(this.attitude, this.upDevice, this.northDevice);
    return this.tiltToHeading(this.fusedTilt, tMs, this.northDevice, this.upDevice, this.fusedSource, NO_FILTER);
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
  compassHeading(tMs: number, headingOfTopDeg: number, accuracyDeg: number, betaDeg = NaN, gammaDeg = NaN): boolean {
    const st = this.state;
    if (!Number.isFinite(tMs) || !Number.isFinite(headingOfTopDeg)) return this.skip('orientation', 'non-finite');
    if (tMs < this.lastOrientationTMs) return this.skip('orientation', 'time-backwards');
    this.lastOrientationTMs = tMs;
    st.tMs = tMs;
    if (this.compassSource !== 'webkit') resetHeadingFilter(this.filter);
    this.compassSource = 'webkit';
    st.source = 'webkit';
    if (!(accuracyDeg >= 0)) return this.noHeading('os-uncalibrated');
    // With the gyroscope (devicemotion's rotationRate) and gravity (its accelerationIncludingGravity),
    // iOS's heading is a measurement of the fused attitude like any platform's.
    if (this.gyroNow(tMs, 'webkit')) {
      // "Up": from the event's own tilt (beta, gamma: iOS's fused attitude), else from gravity.
      const fromAngles = deviceOrientationQuaternion(this.quat, 0, betaDeg, gammaDeg);
      if (fromAngles) {
        quaternionUpNorth(this.upDevice, this.northDevice, this.quat[0], this.quat[1], this.quat[2], this.quat[3]);
      } else {
        const gr = this.gravity;
        if (!gr.have || tMs - gr.lastTMs > this.settings.maxGravityAgeMs) return this.noHeading(gr.have ? 'stale-accelerometer' : 'no-accelerometer');
        // The attitude's when it has one (the accelerometer corrects it), else gravity's.
        if (this.attitude.ready) attitudeUpNorth(this.attitude, this.upDevice, this.northDevice);
        else { const g = gr.g, n = Math.hypot(g[0], g[1], g[2]); this.upDevice[0] = g[0] / n; this.upDevice[1] = g[1] / n; this.upDevice[2] = g[2] / n; }
      }
      // The top edge pointing (nearly) straight up or down has no heading: the gyroscope carries on.
      if (!northOfTopHeading(this.northDevice, this.upDevice, headingOfTopDeg)) {
        if (this.attitude.ready && st.fused && this.fusedHeading(tMs)) { this.refreshTrueHeading(); return true; }
        return this.noHeading('vertical-axis');
      }
      return this.platformFused(tMs, accuracyDeg, fromAngles);
    }
    st.axis = 'screen-up';
    st.magneticHeadingDeg = updateHeadingFilter(this.filter, tMs, wrap360(headingOfTopDeg + st.screenAngleDeg));
    st.noHeadingReason = null;
    st.disturbed = false;
    st.accuracyDeg = Math.min(180, accuracyDeg);
    this.refreshTrueHeading();
    return true;
  }

  /**
   * The default paths with a gyroscope: the platform's attitude (its up and magnetic north, in
   * upDevice / northDevice) is the measurement the gyroscope-fused attitude corrects itself by,
   * as the field is on the raw path. Its heading is judged against the gyroscope (a platform's
   * heading that turns while the phone did not is bent), ridden through, realigned; its up
   * corrects the tilt unless the accelerometer does (iOS). `platformAccuracyDeg`: the platform's
   * own ± (iOS), or NaN.
   */
  private platformFused(tMs: number, platformAccuracyDeg: number, platformTilt: boolean): boolean {
    const st = this.state, att = this.attitude, p = this.platform, up = this.upDevice, north = this.northDevice, c = this.platformJudge;
    if (!att.ready) {
      if (!initAttitude(att, tMs, up[0], up[1], up[2], north[0], north[1], north[2])) return this.noHeading('field-parallel-to-gravity');
      resetPlatformJudge(c);
      clearRewind(this.rewind);
      this.headingConfirmed = false;
    }
    const dtS = Math.min(1, (tMs - this.prevMagTMs) / 1000);
    this.prevMagTMs = tMs;
    if (platformTilt) {
      const tiltSigma = p.tiltSdRad * Math.sqrt(correlatedReadings(p.tiltCorrelationS, dtS));
      tiltUpdate(att, tMs, up[0], up[1], up[2], tiltSigma);
      noteTilt(this.rewind, tMs, up[0], up[1], up[2], tiltSigma);
    }
    const inn = this.innovation;
    const noiseDeg = Number.isFinite(platformAccuracyDeg) ? Math.max(p.headingNoiseDeg, p.accuracyShare * platformAccuracyDeg) : p.headingNoiseDeg;
    const sigmaRad = noiseDeg * RAD_PER_DEG * Math.sqrt(correlatedReadings(p.headingCorrelationS, dtS));
    if (headingInnovation(att, north[0], north[1], north[2], inn)) {
      const gateRad = Math.max(noiseDeg, p.gateFloorDeg) * RAD_PER_DEG;
      const sigmas = Math.abs(inn.innovationRad) / Math.sqrt(inn.predictedVarRad2 + gateRad * gateRad);
      judgePlatform(c, tMs, sigmas, tMs - att.readySinceTMs > p.verifiableAfterS * 1000);
      st.disturbed = c.disturbed;
      st.disturbedReason = c.disturbed ? 'heading-innovation' : null;
      // A bend noticed now was already pulling the heading for a while: take it out.
      if (c.onset && rewindAttitude(this.rewind, att, Math.max(tMs - this.settings.rewindS * 1000, this.realignedTMs))) {
        st.rewinds++;
        headingInnovation(att, north[0], north[1], north[2], inn);
      }
      if (c.use) {
        // How far the platform's headings stray about the gyroscope-carried one, lately (τ 10 s).
        const d = inn.innovationRad * DEG_PER_RAD;
        if (c.realign || !this.headingConfirmed) this.platformScatterVarDeg2 = NaN;
        else if (!Number.isFinite(this.platformScatterVarDeg2)) this.platformScatterVarDeg2 = d * d;
        else if (dtS > 0) this.platformScatterVarDeg2 += (1 - Math.exp(-dtS / PLATFORM_SCATTER_S)) * (d * d - this.platformScatterVarDeg2);
        if (c.realign || !this.headingConfirmed) { loosenHeading(att, tMs, Math.abs(inn.innovationRad) + sigmaRad); this.realignedTMs = tMs; }
        headingUpdate(att, tMs, inn, sigmaRad, p.learnBias && !c.realign);
        this.headingConfirmed = true;
      }
    }
    snapshotAttitude(this.rewind, att, tMs);
    // The platform shows no field: strength and dip are unknown.
    st.fieldUt = 0;
    st.dipDeg = 0;
    // Read before the heading is drawn (which overwrites up and north with the attitude's).
    // A platform heading that disagrees means one of the two is off by about that much (measured
    // on the walks: counting the disagreements the judge leaves out too is what keeps the ± honest
    // on disturbed ones); once a disturbance is declared, the doubt it left is carried instead.
    const innovationDeg = !st.disturbed && headingInnovation(att, north[0], north[1], north[2], inn) ? inn.innovationRad * DEG_PER_RAD : NaN;
    const ok = this.fusedHeading(tMs);
    st.fused = ok;
    if (!ok) return false;
    const a = this.accuracyInputs(tMs, this.fusedTilt.horizontalShare);
    a.residualUt = 0; a.fieldUt = NaN; a.horizontalFieldUt = 1; a.dipDeg = 0;
    a.localFieldUt = NaN; a.localDipDeg = NaN; a.modelFieldUt = NaN; a.modelDipDeg = NaN; a.localFieldSdUt = 0; a.localDipSdDeg = 0;
    a.fused = true;
    a.headingSdDeg = headingSdRad(att) * DEG_PER_RAD;
    a.innovationDeg = innovationDeg;
    a.platformScatterDeg = Number.isFinite(this.platformScatterVarDeg2) ? Math.sqrt(this.platformScatterVarDeg2) : 0;
    st.accuracyDeg = updateAccuracy(this.accuracy, a);
    if (st.accuracyDeg > this.settings.maxAccuracyDeg) return this.noHeading(a.horizontalShare < VERTICAL_SHARE ? 'vertical-axis' : 'disturbed-field');
    this.refreshTrueHeading();
    return true;
  }

  private useFused(tMs: number, source: FusedSource): boolean {
    const st = this.state;
    this.lastOrientationTMs = tMs;
    st.tMs = tMs;
    if (this.gyroNow(tMs, source)) return this.platformFused(tMs, NaN, true);
    if (!this.tiltToHeading(this.tilt, tMs, this.northDevice, this.upDevice, source, FILTERED)) return false;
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
  private tiltToHeading(out: TiltResult, tMs: number, m: Float64Array, a: Float64Array, source: HeadingSource, how: HeadingOptions): boolean {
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
    st.tiltDeg = out.tiltDeg;
    const aNorm = Math.hypot(a[0], a[1], a[2]);
    if (aNorm > 0) { st.upDeviceX = a[0] / aNorm; st.upDeviceY = a[1] / aNorm; }
    if (!out.valid) {
      return this.noHeading(out.horizontalShare < this.settings.tilt.minHorizontalShare ? 'vertical-axis' : 'field-parallel-to-gravity');
    }
    const prev = st.magneticHeadingDeg;
    const filtered = how.filter ? updateHeadingFilter(this.filter, tMs, out.headingDeg, how.settling) : out.headingDeg;
    if (prev !== null && how.filter) {
      const d = wrap180(out.headingDeg - filtered);
      this.innovationVarDeg2 += SCATTER_PER_READING * (d * d - this.innovationVarDeg2);
    }
    st.magneticHeadingDeg = filtered;
    st.noHeadingReason = null;
    return true;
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
    resetGravity(this.gravity);
    this.lastMagTMs = -Infinity;
    this.lastGyroTMs = -Infinity;
    this.lastOrientationTMs = -Infinity;
    resetFrozenCheck(this.frozen);
    resetHeadingFilter(this.filter);
    resetAttitude(this.attitude);
    clearRewind(this.rewind);
    resetStillness(this.stillness);
    this.state.fused = false;
    this.headingConfirmed = false;
    this.cleanFieldSeen = false;
  }

  private noHeading(reason: NoHeadingReason): boolean {
    // No heading is better than a stale or ill-conditioned one: a reference direction that
    // points at the sky has no heading at all, and an old tilt gives a wrong one.
    const st = this.state;
    st.noHeadingReason = reason;
    st.magneticHeadingDeg = null;
    st.headingDeg = null;
    st.accuracyDeg = null;
    if (!st.fused) this.headingConfirmed = false;
    resetHeadingFilter(this.filter);
    return false;
  }

  private skip(stream: keyof SkipCounts, reason: SkipReason): false {
    this.state.skipped[stream]++;
    this.state.lastSkip = { stream, reason };
    return false;
  }
}

/** Standard gravity, m/s² (re-exported for hosts and tests). */
export { G };
