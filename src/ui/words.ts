/** "1 sample", "2 samples", "0 samples": a count with its noun agreeing. */
export const count = (n: number, singular: string, plural = `${singular}s`): string => `${n} ${n === 1 ? singular : plural}`;
