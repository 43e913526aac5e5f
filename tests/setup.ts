/**
 * Run before every test file (vite.config.ts `setupFiles`): a test that reaches its end without
 * one assertion fails, so a test cannot pass by checking nothing.
 */
import { beforeEach, expect } from 'vitest';

beforeEach(() => {
  expect.hasAssertions();
});
