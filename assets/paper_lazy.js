/* Paper figures draws each figure when it comes near the screen, not all fourteen at once.
 *
 * Every part of a paper figure (pages/paper.py) is a div with data-paper-part="N-PART" and holds a
 * dcc.Store {"type": "pf-seen", "index": "N-PART"}; the callback that builds the figure listens to
 * that store. Here (with assets/lazy_graphs.js's watcher, which loads first) the store is set
 * (dash_clientside.set_props) once the part is within a screen of the viewport, so the first
 * screen's figures are built and drawn first and the rest as the reader scrolls (drawing all of them
 * took the browser two to three seconds). Without IntersectionObserver every part is marked at once.
 */
(function () {
    'use strict';

    const MARGIN = '100% 0px';  // a screen above and below: drawn before it is scrolled to

    window.selfcauseWhenNear('data-paper-part', MARGIN, function (el) {
        const key = el.getAttribute('data-paper-part');
        if (!key || el.__paperSeen || !window.dash_clientside || !window.dash_clientside.set_props) {
            return;
        }
        el.__paperSeen = true;
        window.dash_clientside.set_props({type: 'pf-seen', index: key}, {data: 1});
    });
})();
