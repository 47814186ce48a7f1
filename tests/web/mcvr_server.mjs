// Starts `mcvr-server serve` for the browser tests, on a free loopback port,
// and hands back the process, its port and its log lines so far.
import { spawn } from 'node:child_process';

/// Resolves to { child, port, log() } once the server logs `listening`;
/// rejects with its log if it exits first.
export function startServer(server, args) {
  const child = spawn(server, ['serve', '--port', '0', ...args], { stdio: ['ignore', 'ignore', 'pipe'] });
  return new Promise((resolve, reject) => {
    let text = '';
    // Whole lines only: the last may still be arriving.
    const log = () => text.split('\n').slice(0, -1).map((line) => JSON.parse(line));
    child.stderr.on('data', (bytes) => {
      const listening = /"event":"listening"/.test(text);
      text += bytes;
      const m = text.match(/"event":"listening"[^\n]*"port":(\d+)/);
      if (m && !listening) resolve({ child, port: Number(m[1]), log });
    });
    child.on('exit', (code) => reject(new Error(`mcvr-server exited (${code}):\n${text}`)));
  });
}
