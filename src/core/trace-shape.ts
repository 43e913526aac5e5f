/** How large a trace may be; its own module so that the reader and both of its scans share it without importing each other. */

/** Upper bound on rows in one stream: 10 h at 100 Hz. Bigger is an error, not a freeze. */
export const MAX_TRACE_ROWS = 3_600_000;
