/**
 * What the navigation screens need beyond the main screen, in one chunk the page loads the first
 * time a destination, grid north or the place box is used: the geodesic, the UTM grid, the place
 * reader and the QR code.
 */
export { geodesicLeg } from './geodesic';
export { gridConvergenceDeg, utmAt } from './grid';
export { PLACE_FORMATS, parsePlace } from './place';
export { generate as qrCode } from 'lean-qr';
