// Builds the replay viewer: src/main.js -> dist/replay.js (one minified IIFE, CSS inlined),
// replay.html -> dist/replay.html. Run from web/: `npm ci && npm run build`; with an argument,
// into that folder instead of dist/ (CMake: build/share/reldyn/replay).
import { build } from 'esbuild';
import { copyFileSync, mkdirSync, readFileSync, statSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const dist = process.argv[2] ? resolve(process.argv[2]) : join(here, 'dist');
mkdirSync(dist, { recursive: true });
const pkg = (name) => JSON.parse(readFileSync(join(here, '..', 'node_modules', name, 'package.json'), 'utf8')).version;

await build({
  entryPoints: [join(here, 'src', 'main.js')],
  outfile: join(dist, 'replay.js'),
  bundle: true,
  format: 'iife',
  platform: 'browser',
  target: ['es2020', 'chrome90', 'firefox90', 'safari15'],
  minify: true,
  legalComments: 'eof',
  loader: { '.css': 'text' },
  banner: { js: `/* reldyn replay viewer (docs/replay.md); bundles three ${pkg('three')} and uPlot ${pkg('uplot')}, MIT licensed, notices at the end */` },
  logLevel: 'warning',
});
copyFileSync(join(here, 'replay.html'), join(dist, 'replay.html'));
const kb = (f) => (statSync(join(dist, f)).size / 1024).toFixed(0);
console.log(`built ${join(dist, 'replay.js')} (${kb('replay.js')} KiB), ${join(dist, 'replay.html')}`);
