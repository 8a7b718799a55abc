/* Every figure can be saved: an SVG button beside plotly's camera (PNG), both named after the figure.
 *
 * The figures' configuration is pages/_common.py's GRAPH_CONFIG; a mode bar button that runs code
 * cannot travel in it (JSON has no functions), so this wraps Plotly.newPlot and Plotly.react, the
 * two calls dcc.Graph draws with, and adds the button to the config of every figure that shows a
 * mode bar. It also names the downloads selfcause-ID.png and selfcause-ID.svg (ID: the graph's id).
 */
(function () {
    'use strict';

    function figureName(gd) {
        const holder = gd.closest('[id]');
        let id = holder ? holder.id : '';
        if (id.charAt(0) === '{') {  // a pattern-matching id: {"index": "3-main", "type": "pf-graph"}
            try {
                const parsed = JSON.parse(id);
                id = Object.keys(parsed).sort().map(function (k) { return parsed[k]; }).join('-');
            } catch (err) { /* keep it as it is */ }
        }
        id = id.replace(/[^A-Za-z0-9_-]+/g, '-').replace(/^-+|-+$/g, '');
        return 'selfcause' + (id ? '-' + id : '');
    }

    // One button object for every figure and every redraw: Plotly.react compares the new config
    // with the old one key by key, and a new button (a new click function) each time would make it
    // throw the figure away and draw it again from scratch on every update.
    let theSvgButton = null;

    function svgButton(Plotly) {
        if (theSvgButton === null) {
            theSvgButton = makeSvgButton(Plotly);
        }
        return theSvgButton;
    }

    function makeSvgButton(Plotly) {
        return {
            name: 'selfcause-svg',
            title: 'Download plot as SVG',
            icon: {
                width: 1000, height: 1000,
                // a down arrow into a tray
                path: 'M450 100h100v430l150-150 70 70-270 270-270-270 70-70 150 150z' +
                      'M100 750h100v100h600v-100h100v200h-800z',
                transform: 'matrix(1 0 0 1 0 0)',  // drawn top down
            },
            click: function (gd) {
                const options = (gd._context && gd._context.toImageButtonOptions) || {};
                Plotly.downloadImage(gd, {format: 'svg', filename: options.filename || figureName(gd),
                                          width: options.width, height: options.height});
            },
        };
    }

    function withDownloads(Plotly, gd, config) {
        if (!config || config.displayModeBar === false || config.staticPlot) {
            return config;
        }
        const out = Object.assign({}, config);
        const element = typeof gd === 'string' ? document.getElementById(gd) : gd;
        out.toImageButtonOptions = Object.assign(
            {filename: element ? figureName(element) : 'selfcause'}, config.toImageButtonOptions || {});
        const svg = svgButton(Plotly);
        const named = function (b) { return b === svg.name || (b && b.name === svg.name); };
        if (Array.isArray(config.modeBarButtons)) {  // a full list: the SVG button joins its last group
            const groups = config.modeBarButtons.map(function (g) { return g.slice(); });
            if (!groups.some(function (g) { return g.some(named); })) {
                if (!groups.length) { groups.push([]); }
                groups[groups.length - 1].push(svg);
            }
            out.modeBarButtons = groups;
        } else {
            const added = (config.modeBarButtonsToAdd || []).filter(function (b) { return !named(b); });
            out.modeBarButtonsToAdd = added.concat([svg]);
        }
        return out;
    }

    function patch(Plotly) {
        if (!Plotly || Plotly.__selfcauseDownloads) {
            return;
        }
        ['newPlot', 'react'].forEach(function (fn) {
            const original = Plotly[fn];
            if (typeof original !== 'function') { return; }
            Plotly[fn] = function (gd, data, layout, config) {
                if (arguments.length === 2 && data && !Array.isArray(data) && typeof data === 'object') {
                    // the one-object form dcc.Graph uses: {data, layout, frames, config}
                    const figure = Object.assign({}, data, {config: withDownloads(Plotly, gd, data.config || {})});
                    return original.call(this, gd, figure);
                }
                return original.call(this, gd, data, layout, withDownloads(Plotly, gd, config || {}));
            };
        });
        Plotly.__selfcauseDownloads = true;
    }

    if (window.Plotly) {
        patch(window.Plotly);
    } else {  // plotly.js is loaded after this file: patch it the moment it is defined
        let current;
        Object.defineProperty(window, 'Plotly', {
            configurable: true,
            enumerable: true,
            get: function () { return current; },
            set: function (value) { current = value; patch(value); },
        });
    }
}());
