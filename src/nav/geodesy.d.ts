/** The parts of Chris Veness's `geodesy` (MIT) this app uses; the package ships no types. */
declare module 'geodesy/mgrs.js' {
  export class LatLon {
    constructor(lat: number, lon: number);
    readonly lat: number;
    readonly lon: number;
    toUtm(zoneOverride?: number): Utm;
  }
  export class Utm {
    constructor(zone: number, hemisphere: 'N' | 'S', easting: number, northing: number);
    readonly zone: number;
    readonly hemisphere: 'N' | 'S';
    readonly easting: number;
    readonly northing: number;
    /** Bearing of grid north clockwise from true north, degrees. */
    readonly convergence: number | null;
    readonly scale: number | null;
    static parse(text: string): Utm;
    toLatLon(): LatLon & { convergence: number; scale: number };
    toMgrs(): Mgrs;
  }
  export default class Mgrs {
    static parse(text: string): Mgrs;
    toUtm(): Utm;
    toString(digits?: number): string;
  }
  export const Dms: {
    /** Degrees from "51° 28′ 40.37″ N", "51 28 40.37 N", "-0.00" …; NaN when it is not one. */
    parse(text: string | number): number;
  };
}
