// node view.mjs ASSET [PORT]: serves the viewer with the asset and prints the address to open in
// a browser (orbit with the mouse; add &look=base-colour for what a plain glTF viewer shows).
import { serveViewer } from './server.mjs';

const [asset, port = '8080'] = process.argv.slice(2);
if (!asset) {
  console.error('usage: node view.mjs ASSET.glb|ASSET.gltf [PORT]');
  process.exit(2);
}
const server = await serveViewer({ asset, port: Number(port) });
console.log(`Open http://127.0.0.1:${server.address().port}/index.html?asset=/asset (Ctrl+C stops)`);
