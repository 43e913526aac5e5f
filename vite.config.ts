import basicSsl from '@vitejs/plugin-basic-ssl';
import { defineConfig } from 'vitest/config';

export default defineConfig(({ command }) => ({
  // `npm start` serves over HTTPS with a self-signed certificate: phones only expose motion
  // sensors to secure contexts, and a phone reaches this machine by its LAN address, not localhost.
  plugins: command === 'serve' && !process.env.VITEST && !process.env.COMPASS_HTTP ? [basicSsl()] : [],
  worker: { format: 'es' },
  build: { target: 'es2022' },
  test: {
    include: ['tests/**/*.test.ts'],
    environment: 'node',
    testTimeout: 60_000,
  },
}));
