// Reference output of an UpscalerJS ESRGAN model, computed by TensorFlow.js
// (@tensorflow/tfjs, pure-JavaScript CPU backend) on Node.
//
//   node esrgan_reference.js TFJS_NODE_MODULES PACKAGE_DIR SCALE IN.f32 HEIGHT WIDTH OUT_PREFIX
//
// IN.f32 holds HEIGHT x WIDTH x 3 little-endian float32 RGB values in 0..255,
// row-major. Writes OUT_PREFIX.raw.f32 (the network's prediction, in the model's
// own value range) and OUT_PREFIX.final.f32 (after UpscalerJS's output scaling:
// clipped and mapped to 0..255), both (SCALE*HEIGHT) x (SCALE*WIDTH) x 3.
//
// The model definition (custom layers, input and output ranges) comes from the
// package's own JavaScript, so this program shares no code with the native loader.
'use strict';
const fs = require('fs');
const path = require('path');

const [nodeModules, packageDir, scaleArg, inPath, hArg, wArg, outPrefix] = process.argv.slice(2);
const tf = require(path.join(nodeModules, '@tensorflow/tfjs'));

// A tf.io.IOHandler reading model.json and its weight shards from disk.
function fileHandler(modelJsonPath) {
  return {
    load: async () => {
      const json = JSON.parse(fs.readFileSync(modelJsonPath, 'utf8'));
      const dir = path.dirname(modelJsonPath);
      const weightSpecs = [];
      const buffers = [];
      for (const group of json.weightsManifest) {
        weightSpecs.push(...group.weights);
        for (const p of group.paths) buffers.push(fs.readFileSync(path.join(dir, p)));
      }
      const all = Buffer.concat(buffers);
      const weightData = all.buffer.slice(all.byteOffset, all.byteOffset + all.byteLength);
      return {modelTopology: json.modelTopology, weightSpecs, weightData,
              format: json.format, generatedBy: json.generatedBy, convertedBy: json.convertedBy};
    },
  };
}

// The package's model definition: registers its custom layers (setup) and says
// which value range the network expects.
function modelDefinition(pkgDir, scale) {
  const name = JSON.parse(fs.readFileSync(path.join(pkgDir, 'package.json'), 'utf8')).name;
  const folder = name.split('/').pop();
  const mod = require(path.join(pkgDir, 'dist/cjs/models', folder, 'src', `x${scale}`, 'cjs.js'));
  return mod.default || mod;
}

async function main() {
  await tf.setBackend('cpu');
  const scale = Number(scaleArg), h = Number(hArg), w = Number(wArg);
  const def = modelDefinition(packageDir, scale);
  if (def.setup) def.setup(tf);
  const model = await tf.loadLayersModel(fileHandler(path.join(packageDir, def._internals.path)));
  const buf = fs.readFileSync(inPath);
  const pixels = new Float32Array(buf.buffer, buf.byteOffset, h * w * 3);
  let x = tf.tensor4d(pixels, [1, h, w, 3]);
  // UpscalerJS scaleIncomingPixels / scaleOutput (upscaler 1.0.0, shared/tensor-utils.js).
  const inTop = def.inputRange ? def.inputRange[1] : 255;
  const outTop = def.outputRange ? def.outputRange[1] : 255;
  if (inTop === 1) x = tf.mul(x, 1 / 255);
  const raw = model.predict(x);
  const final = raw.clipByValue(0, outTop).mul(outTop === 1 ? 255 : 1);
  fs.writeFileSync(outPrefix + '.raw.f32', Buffer.from((await raw.data()).buffer));
  fs.writeFileSync(outPrefix + '.final.f32', Buffer.from((await final.data()).buffer));
  console.log(JSON.stringify({backend: tf.getBackend(), tfjs: tf.version.tfjs, shape: raw.shape,
                              inputRange: def.inputRange, outputRange: def.outputRange}));
}

main().catch((e) => { console.error(e.stack || String(e)); process.exit(1); });
