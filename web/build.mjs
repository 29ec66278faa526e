// Builds the browser app into one folder that `unisat serve` serves as static files:
//   node build.mjs OUT_DIR
// Everything comes from node_modules (no CDN): one ES module bundle (app.js), the style
// sheets the modules import (app.css), their source maps and the page. The output depends
// only on the sources and the lock file.
import { build } from 'esbuild';
import { copyFileSync, mkdirSync, rmSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const out = resolve(process.argv[2] ?? join(here, 'dist'));
rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });

await build({
  entryPoints: [join(here, 'src/main.js')],
  bundle: true,
  format: 'esm',
  target: 'es2022',
  minify: true,
  sourcemap: true,
  legalComments: 'linked',
  outfile: join(out, 'app.js'),
  logLevel: 'warning',
});
for (const f of ['index.html']) copyFileSync(join(here, 'src', f), join(out, f));
console.log(`web app built in ${out}`);
