// A small viewer of the assets `aspect export` writes (README, "Exported assets"), on three.js:
// with the ASPECT_view_dependent_texture extension the surface is drawn through the asset's own
// reference shader; with ?look=base-colour (or on an asset without the extension) as any glTF
// viewer draws it, from the base colour texture. Everything is local: no network at run time.
//
// Parameters: asset=URL (a .glb or .gltf), camera=URL (an Aspect camera.json of the eye / target /
// up / fov_y_deg form: the picture is drawn once from it, at its size) or none (orbit with the
// mouse), look=view-dependent|base-colour, report=URL (the drawn picture is POSTed there as a PNG
// data URL: how the tests capture it).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { decodeWaveletPages } from './wavelet.js';

const EXTENSION = 'ASPECT_view_dependent_texture';
const TABLE_WIDTH = 4096;  // texels per row of the chart and cell tables

// An image of the asset as 8-bit RGBA, decoded without colour conversion (the bytes are sRGB).
async function decodeImage(parser, imageIndex) {
  const def = parser.json.images[imageIndex];
  const view = await parser.getDependency('bufferView', def.bufferView);
  const bitmap = await createImageBitmap(new Blob([view], { type: def.mimeType }),
                                         { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d', { willReadFrequently: true });
  context.drawImage(bitmap, 0, 0);
  const data = context.getImageData(0, 0, bitmap.width, bitmap.height).data;
  return { data, width: bitmap.width, height: bitmap.height };
}

// A buffer view of RGBA texels, two an entry, as a texture TABLE_WIDTH texels wide: float32, or
// half floats (the cell frames from version 2 on).
async function tableTexture(parser, bufferView, count, halves = false) {
  const bytes = await parser.getDependency('bufferView', bufferView);
  const texels = count * 2;
  const rows = Math.max(1, Math.ceil(texels / TABLE_WIDTH));
  const data = halves ? new Uint16Array(rows * TABLE_WIDTH * 4)
                      : new Float32Array(rows * TABLE_WIDTH * 4);
  data.set(halves ? new Uint16Array(bytes, 0, count * 8) : new Float32Array(bytes, 0, count * 8));
  const texture = new THREE.DataTexture(data, TABLE_WIDTH, rows, THREE.RGBAFormat,
                                        halves ? THREE.HalfFloatType : THREE.FloatType);
  texture.minFilter = texture.magFilter = THREE.NearestFilter;
  texture.needsUpdate = true;
  return texture;
}

// The extension's pages, page p at the top left of layer p: its images, or its wavelet decoded.
async function pagesTexture(parser, ext) {
  const [width, height] = ext.layerSize;
  let layers, data;
  if (ext.wavelet) {
    const stored = await parser.getDependency('bufferView', ext.wavelet.bufferView);
    layers = ext.wavelet.pageCount;
    data = decodeWaveletPages(stored, ext.charts.count, width, height, ext.colorScale);
    if (data.length !== width * height * 4 * layers)
      throw new Error('the wavelet does not hold pageCount pages');
  } else {
    layers = ext.pages.length;
    data = new Uint8Array(width * height * 4 * layers);
  }
  for (let p = 0; p < (ext.wavelet ? 0 : layers); ++p) {
    const image = await decodeImage(parser, parser.json.textures[ext.pages[p].index].source);
    if (image.width > width || image.height > height) throw new Error('a page exceeds layerSize');
    for (let y = 0; y < image.height; ++y)
      data.set(image.data.subarray(y * image.width * 4, (y + 1) * image.width * 4),
               (p * height + y) * width * 4);
  }
  const texture = new THREE.DataArrayTexture(data, width, height, layers);
  texture.format = THREE.RGBAFormat;
  texture.type = THREE.UnsignedByteType;
  texture.colorSpace = THREE.SRGBColorSpace;  // sampled as linear, before filtering
  texture.minFilter = texture.magFilter = THREE.LinearFilter;
  texture.generateMipmaps = false;
  texture.flipY = false;
  texture.needsUpdate = true;
  return texture;
}

// The extension's reference shader on the primitive's geometry.
async function viewDependentMaterial(parser, ext, geometry) {
  for (const [input, semantic] of Object.entries(ext.attributes)) {
    const attribute = geometry.getAttribute(semantic.toLowerCase());
    if (!attribute) throw new Error('the asset has no ' + semantic);
    geometry.setAttribute(input, attribute);
  }
  // three.js puts its own #version line first (glslVersion) and its defines after it.
  const strip = (source) => source.replace(/^\s*#version[^\n]*\n/, '');
  return new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3,
    vertexShader: strip(ext.shader.vertex),
    fragmentShader: strip(ext.shader.fragment),
    uniforms: {
      clipFromModel: { value: new THREE.Matrix4() },
      eyeModel: { value: new THREE.Vector3() },
      pages: { value: await pagesTexture(parser, ext) },
      chartTable: { value: await tableTexture(parser, ext.charts.bufferView, ext.charts.count) },
      cellFrames: { value: await tableTexture(parser, ext.cells.bufferView, ext.cells.count,
                                              ext.version >= 2) },
      colorScale: { value: ext.colorScale },
      holeColor: { value: new THREE.Vector3(...ext.holeColor) },
      encodeSrgb: { value: true },  // the canvas is sRGB; a raw shader's output is not converted
    },
  });
}

async function cameraFrom(url) {
  const json = await (await fetch(url)).json();
  if (!json.eye || !json.target || !json.fov_y_deg)
    throw new Error('the viewer takes cameras of the eye / target / up / fov_y_deg form');
  return json;
}

export async function startViewer(params, status) {
  try {
    const look = params.get('look') || 'view-dependent';
    const fixed = params.get('camera') ? await cameraFrom(params.get('camera')) : null;
    const width = fixed ? fixed.width : window.innerWidth;
    const height = fixed ? fixed.height : window.innerHeight;
    const renderer = new THREE.WebGLRenderer({ antialias: false, alpha: true,
                                               preserveDrawingBuffer: true });
    renderer.setPixelRatio(1);
    renderer.setSize(width, height);
    renderer.setClearColor(0x000000, 0);
    document.body.appendChild(renderer.domElement);

    const gltf = await new GLTFLoader().loadAsync(params.get('asset'));
    const parser = gltf.parser;
    const scene = gltf.scene;
    let mesh = null;
    scene.traverse((o) => { if (o.isMesh && !mesh) mesh = o; });
    if (!mesh) throw new Error('the asset has no mesh');
    const primitive = parser.json.meshes[0].primitives[0];
    const ext = primitive.extensions && primitive.extensions[EXTENSION];
    if (ext && look === 'view-dependent')
      mesh.material = await viewDependentMaterial(parser, ext, mesh.geometry);
    const shaded = mesh.material.isRawShaderMaterial ? mesh.material : null;

    const box = new THREE.Box3().setFromObject(scene);
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3()).length();
    const camera = new THREE.PerspectiveCamera(fixed ? fixed.fov_y_deg : 35, width / height,
                                               size * 1e-3, size * 100);
    if (fixed) {
      camera.up.fromArray(fixed.up || [0, 1, 0]);
      camera.position.fromArray(fixed.eye);
      camera.lookAt(new THREE.Vector3().fromArray(fixed.target));
      // Near and far around the surface, as Aspect's own renderer sets them.
      const distance = camera.position.distanceTo(centre);
      camera.near = Math.max(distance - size, distance * 1e-3);
      camera.far = distance + size;
      camera.updateProjectionMatrix();
    } else {
      camera.position.copy(centre).add(new THREE.Vector3(0, 0.3, 1).multiplyScalar(size));
      camera.lookAt(centre);
    }

    const draw = () => {
      scene.updateMatrixWorld();
      camera.updateMatrixWorld();
      if (shaded) {
        shaded.uniforms.clipFromModel.value.multiplyMatrices(camera.projectionMatrix,
                                                            camera.matrixWorldInverse)
            .multiply(mesh.matrixWorld);
        shaded.uniforms.eyeModel.value.copy(camera.position)
            .applyMatrix4(mesh.matrixWorld.clone().invert());
      }
      renderer.render(scene, camera);
    };
    status.textContent = (shaded ? 'view-dependent' : 'base colour') + ': ' + params.get('asset');
    if (fixed) {
      draw();
      status.textContent = 'drawn';
      if (params.get('report'))
        await fetch(params.get('report'), { method: 'POST',
                                             body: renderer.domElement.toDataURL('image/png') });
      return;
    }
    const controls = new OrbitControls(camera, renderer.domElement);
    controls.target.copy(centre);
    controls.addEventListener('change', draw);
    window.addEventListener('resize', () => {
      camera.aspect = window.innerWidth / window.innerHeight;
      camera.updateProjectionMatrix();
      renderer.setSize(window.innerWidth, window.innerHeight);
      draw();
    });
    controls.update();
    draw();
  } catch (error) {
    status.textContent = 'error: ' + error.message;
    if (params.get('report'))
      await fetch(params.get('report'), { method: 'POST', body: 'error: ' + error.message });
  }
}
