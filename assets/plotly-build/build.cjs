'use strict';
// Builds ../plotly-selfcause-<version>.min.js from entry.cjs with the esbuild settings plotly.js's own
// bundles use (an IIFE defining the global Plotly, minified, ES2016). Run: npm ci && npm run build.
const fs = require('fs');
const path = require('path');
const esbuild = require('esbuild');

const version = require('plotly.js/package.json').version;
const traces = ['scatter', 'bar', 'box', 'heatmap'];
const out = path.join(__dirname, '..', `plotly-selfcause-${version}.min.js`);

esbuild.build({
    entryPoints: [path.join(__dirname, 'entry.cjs')],
    outfile: out,
    format: 'iife',
    globalName: 'Plotly',
    bundle: true,
    minify: true,
    legalComments: 'eof',
    target: 'es2016',
    alias: { regl: '@plotly/regl', stream: 'stream-browserify' },
    define: { global: 'window', 'define.amd': 'false', 'process.env.NODE_DEBUG': 'false' },
    banner: {
        js: `/**\n* plotly.js v${version} (selfcause bundle: ${traces.join(', ')})\n` +
            '* Copyright 2012-2026, Plotly, Inc. Licensed under the MIT license\n' +
            '* Built by assets/plotly-build/build.cjs\n*/'
    },
    logLevel: 'info'
}).then(() => {
    // maplibre's stylesheet, required only by map traces (never registered here), lands beside the bundle
    fs.rmSync(out.replace(/\.js$/, '.css'), { force: true });
}).catch(() => process.exit(1));
