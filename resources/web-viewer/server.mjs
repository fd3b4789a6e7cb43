// The viewer's files, one asset and optionally one camera, served on a local port (a browser
// loads ES modules only over HTTP). capture.mjs and view.mjs start it.
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const types = { '.html': 'text/html', '.js': 'text/javascript', '.json': 'application/json' };

// Serves /asset, /camera and the viewer's own files; a POST to /result goes to onResult(body).
// Resolves to the server once it listens (server.address().port).
export function serveViewer({ asset, camera = null, port = 0, onResult = null }) {
  const server = http.createServer((request, response) => {
    const url = new URL(request.url, 'http://localhost');
    if (request.method === 'POST' && url.pathname === '/result' && onResult) {
      const chunks = [];
      request.on('data', (c) => chunks.push(c));
      request.on('end', () => {
        response.end();
        onResult(Buffer.concat(chunks).toString());
      });
      return;
    }
    let file = null;
    if (url.pathname === '/asset') file = asset;
    else if (url.pathname === '/camera' && camera) file = camera;
    else {
      let local = null;
      try {
        local = path.join(here, path.normalize(decodeURIComponent(url.pathname)));
      } catch {
        // a malformed escape: not a file of ours
      }
      if (local && local.startsWith(here + path.sep)) file = local;
    }
    if (!file) {
      response.statusCode = 404;
      return response.end();
    }
    fs.readFile(file, (error, data) => {
      if (error) {
        response.statusCode = 404;
        return response.end();
      }
      response.setHeader('Content-Type', types[path.extname(file)] || 'application/octet-stream');
      response.end(data);
    });
  });
  return new Promise((resolve, reject) => {
    server.on('error', reject);
    server.listen(port, '127.0.0.1', () => resolve(server));
  });
}
