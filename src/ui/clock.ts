/** "1:05": a recording's time, minutes and seconds, as the Record button and the summary show it. */
export const clock = (seconds: number): string => `${Math.floor(seconds / 60)}:${String(Math.floor(seconds % 60)).padStart(2, '0')}`;
