// Loads a glTF splat file with three.js's own GLTFLoader and its KHR_gaussian_splatting plugin
// (GLTFGaussianSplatLoaderExtension), as a web page would, and prints what three.js made of it
// as JSON: per splat object its world matrix, the centres, the six covariance terms
// (xx, xy, xz, yy, yz, zz) and the RGBA colour bytes. Usage:
//   node three_gltf_read.mjs THREE_PACKAGE_DIR FILE
// THREE_PACKAGE_DIR is the installed `three` package (scripts/setup.sh pins it).
import { readFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [threeDir, file] = process.argv.slice(2);
const jsm = (p) => pathToFileURL(resolve(threeDir, 'examples/jsm', p)).href;
const { GLTFLoader } = await import(jsm('loaders/GLTFLoader.js'));
const { GLTFGaussianSplatLoaderExtension } = await import(jsm('loaders/GLTFGaussianSplatLoaderExtension.js'));

// Node has no ProgressEvent, which three's FileLoader sends while a .bin streams in.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};

// A .gltf names its .bin by URI: serve relative URIs from the file's folder.
globalThis.fetch = async (url) => {
  const path = decodeURIComponent(new URL(typeof url === 'string' ? url : url.url).pathname);
  const bytes = readFileSync(path);
  return new Response(bytes, { status: 200 });
};

const loader = new GLTFLoader();
loader.register((parser) => new GLTFGaussianSplatLoaderExtension(parser));
const data = readFileSync(file);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
const base = pathToFileURL(dirname(resolve(file)) + '/').href;
loader.parse(buffer, base, (gltf) => {
  gltf.scene.updateMatrixWorld(true);
  const splats = [];
  gltf.scene.traverse((o) => {
    if (!o.isGaussianSplat) return;
    const g = o.splatGeometry;
    splats.push({
      matrixWorld: Array.from(o.matrixWorld.elements),
      centers: Array.from(g.getAttribute('position').array),
      covariances: Array.from(g.getAttribute('covariance').array),
      colors: Array.from(g.getAttribute('color').array),
    });
  });
  process.stdout.write(JSON.stringify({ splats }));
}, (error) => {
  process.stderr.write(String(error && error.stack || error) + '\n');
  process.exit(1);
});
