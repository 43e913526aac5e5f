/**
 * What a recording needs only when it is stopped or offered again, in one chunk the page loads
 * then: building the file from its chunks, and the words for what it holds. The recorder itself
 * (trace-recording.ts) is in the main bundle; this is not, to keep the first load small.
 */
export { assemble, discard, finish, unfinished } from './trace-assembly';
export { describeRecording } from './recording-summary';
