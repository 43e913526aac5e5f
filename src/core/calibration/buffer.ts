/**
 * The orientation-diverse sample buffer. A reading is kept only when the attitude has changed
 * enough since the last kept one (the thesis's accelerometer gate, and the field's direction
 * about the offset estimate once there is one), and samples are
 * binned by the direction of (raw − centre) on an equal-area grid, each bin holding a few, so
 * that no orientation dominates and memory is fixed. The centre is the best offset estimate
 * so far; when it moves, the samples are binned again.
 */

export interface SampleBufferSettings {
  /** Latitude bands of equal height in z, hence of equal area (Archimedes). */
  bands: number;
  /** Longitude sectors per band. */
  sectors: number;
  /** Samples kept per bin (the newest). */
  perBin: number;
  /** A reading is a new sample only when gravity, or the field about the centre, has turned this far since the last one, degrees. */
  minAttitudeChangeDeg: number;
  /** Re-bin when the centre moves more than this, µT. */
  rebinUt: number;
}

export const defaultSampleBufferSettings: Readonly<SampleBufferSettings> = {
  bands: 8,
  sectors: 12,
  perBin: 4,
  minAttitudeChangeDeg: 8,
  rebinUt: 3,
};

export class SampleBuffer {
  readonly settings: SampleBufferSettings;
  readonly bins: number;
  readonly capacity: number;
  /** Slot s holds a sample when `used[s]`; bin b owns slots b·perBin … b·perBin + perBin − 1. */
  private readonly raw: Float64Array;
  private readonly tMs: Float64Array;
  private readonly used: Uint8Array;
  private readonly centre = new Float64Array(3);
  private readonly lastGravity = new Float64Array(3);
  private haveLastGravity = false;
  private readonly lastField = new Float64Array(3);
  private haveLastField = false;
  /**
   * Whether the centre is an offset estimate yet. Until it is, binning around the origin
   * would put every sample of a phone with a 400 µT offset into one bin, so samples are kept
   * in arrival order instead.
   */
  centred = false;
  private cosMinChange: number;
  private count = 0;
  /** Readings offered and samples kept, for the record. */
  offered = 0;

  constructor(settings: Partial<SampleBufferSettings> = {}) {
    this.settings = { ...defaultSampleBufferSettings, ...settings };
    this.bins = this.settings.bands * this.settings.sectors;
    this.capacity = this.bins * this.settings.perBin;
    this.raw = new Float64Array(this.capacity * 3);
    this.tMs = new Float64Array(this.capacity);
    this.used = new Uint8Array(this.capacity);
    this.cosMinChange = Math.cos((this.settings.minAttitudeChangeDeg * Math.PI) / 180);
  }

  get size(): number {
    return this.count;
  }

  /** Bytes held by the buffer's arrays. */
  get bytes(): number {
    return this.raw.byteLength + this.tMs.byteLength + this.used.byteLength + 48;
  }

  private binOf(x: number, y: number, z: number): number {
    const dx = x - this.centre[0],
      dy = y - this.centre[1],
      dz = z - this.centre[2];
    const n = Math.sqrt(dx * dx + dy * dy + dz * dz);
    if (!(n > 0)) return 0;
    const { bands, sectors } = this.settings;
    const band = Math.min(bands - 1, Math.max(0, Math.floor(((dz / n + 1) / 2) * bands)));
    const sector = Math.min(sectors - 1, Math.max(0, Math.floor(((Math.atan2(dy, dx) + Math.PI) / (2 * Math.PI)) * sectors)));
    return band * sectors + sector;
  }

  /** Puts a sample in its bin (any slot before there is a centre), replacing the oldest when full. */
  private place(tMs: number, x: number, y: number, z: number): void {
    const per = this.settings.perBin;
    const first = this.centred ? this.binOf(x, y, z) * per : 0;
    const last = this.centred ? first + per : this.capacity;
    let slot = -1;
    for (let k = first; k < last; k++) {
      if (!this.used[k]) {
        slot = k;
        break;
      }
      if (slot < 0 || this.tMs[k] < this.tMs[slot]) slot = k;
    }
    if (!this.used[slot]) {
      this.used[slot] = 1;
      this.count++;
    }
    this.tMs[slot] = tMs;
    this.raw[3 * slot] = x;
    this.raw[3 * slot + 1] = y;
    this.raw[3 * slot + 2] = z;
  }

  /**
   * Offers a raw reading (µT) with the gravity estimate of the moment (any length, device
   * frame). Returns whether it was kept.
   */
  add(tMs: number, x: number, y: number, z: number, gx: number, gy: number, gz: number): boolean {
    this.offered++;
    const gn = Math.sqrt(gx * gx + gy * gy + gz * gz);
    if (!(gn > 0) || !Number.isFinite(x + y + z)) return false;
    const ux = gx / gn,
      uy = gy / gn,
      uz = gz / gn;
    // Once there is a centre, the field's own direction about it counts too: a phone turned only
    // about the vertical says nothing new about the vertical offset, but it does about the
    // horizontal ones, which an offset-only update can use (a hard iron that moved since the
    // calibration was made).
    const fx = x - this.centre[0],
      fy = y - this.centre[1],
      fz = z - this.centre[2];
    const fn = Math.sqrt(fx * fx + fy * fy + fz * fz);
    const fieldTurned =
      this.centred && fn > 0 && this.haveLastField && (fx * this.lastField[0] + fy * this.lastField[1] + fz * this.lastField[2]) / fn <= this.cosMinChange;
    if (this.haveLastGravity && !fieldTurned) {
      const c = ux * this.lastGravity[0] + uy * this.lastGravity[1] + uz * this.lastGravity[2];
      if (c > this.cosMinChange) return false;
    }
    this.lastGravity[0] = ux;
    this.lastGravity[1] = uy;
    this.lastGravity[2] = uz;
    this.haveLastGravity = true;
    if (fn > 0) {
      this.lastField[0] = fx / fn;
      this.lastField[1] = fy / fn;
      this.lastField[2] = fz / fn;
      this.haveLastField = true;
    }
    this.place(tMs, x, y, z);
    return true;
  }

  /** Moves the binning centre (the offset estimate); re-bins when it moved enough. */
  setCentre(x: number, y: number, z: number): void {
    if (!Number.isFinite(x + y + z)) return;
    const d = Math.hypot(x - this.centre[0], y - this.centre[1], z - this.centre[2]);
    if (this.centred && !(d > this.settings.rebinUt)) return;
    this.centre[0] = x;
    this.centre[1] = y;
    this.centre[2] = z;
    this.centred = true;
    // Newest first, so that where a bin now overflows the newest survive.
    const order: number[] = [];
    for (let s = 0; s < this.capacity; s++) if (this.used[s]) order.push(s);
    order.sort((a, b) => this.tMs[b] - this.tMs[a]);
    const raw = order.map((s) => [this.tMs[s], this.raw[3 * s], this.raw[3 * s + 1], this.raw[3 * s + 2]]);
    this.used.fill(0);
    this.count = 0;
    for (let i = raw.length - 1; i >= 0; i--) this.place(raw[i][0], raw[i][1], raw[i][2], raw[i][3]);
  }

  /** Copies the samples into `out` (3 per sample) and returns how many. */
  copySamples(out: Float64Array): number {
    let n = 0;
    for (let s = 0; s < this.capacity; s++) {
      if (!this.used[s]) continue;
      out[3 * n] = this.raw[3 * s];
      out[3 * n + 1] = this.raw[3 * s + 1];
      out[3 * n + 2] = this.raw[3 * s + 2];
      n++;
    }
    return n;
  }

  /** Share of bins holding at least one sample, [0, 1]; 0 until there is a centre to bin around. */
  coverage(): number {
    return this.centred ? this.filledBins() / this.bins : 0;
  }

  filledBins(): number {
    const per = this.settings.perBin;
    let filled = 0;
    for (let b = 0; b < this.bins; b++) {
      for (let k = b * per; k < b * per + per; k++)
        if (this.used[k]) {
          filled++;
          break;
        }
    }
    return filled;
  }

  /** Samples per bin, band-major (bands × sectors), into `out`. */
  binCounts(out: Uint8Array): Uint8Array {
    const per = this.settings.perBin;
    for (let b = 0; b < this.bins; b++) {
      let c = 0;
      for (let k = b * per; k < b * per + per; k++) c += this.used[k];
      out[b] = c;
    }
    return out;
  }

  clear(): void {
    this.used.fill(0);
    this.count = 0;
    this.haveLastGravity = false;
    this.haveLastField = false;
    this.centred = false;
  }
}
