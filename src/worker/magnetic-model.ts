/** The worker's magnetic model: NOAA's WMM2025.COF, bundled as text. */
import cofText from '../../wmm/WMM2025.COF?raw';
import { createMagneticModel, parseCof } from '../core';

export const magneticModel = createMagneticModel([parseCof(cofText)]);
