/* A graph far below the first screen gets its figure only as the reader scrolls toward it.
 *
 * pages/_analysis_common.py's lazy_graph puts the graph in a div with data-lazy-seen="STORE" and
 * keeps its figure in a dcc.Store until the div comes within half a screen of the viewport. Here an
 * IntersectionObserver then sets STORE's data to 1 (dash_clientside.set_props) and marks the div
 * data-lazy-shown; a clientside callback gives the graph its figure from then on. Half a screen
 * ahead, the figure is drawn before it is scrolled to; a first load draws only what is near the
 * first screen (Lesions' lesioned time series is 1.8 screens down at 1280x800: 150-250 ms less).
 * Without IntersectionObserver every such graph is marked at once.
 */
(function () {
    'use strict';

    const MARGIN = '50% 0px';
    let observer = null;

    function mark(el) {
        const store = el.getAttribute('data-lazy-seen');
        if (!store || el.hasAttribute('data-lazy-shown') || !window.dash_clientside
                || !window.dash_clientside.set_props) {
            return;
        }
        el.setAttribute('data-lazy-shown', '');
        window.dash_clientside.set_props(store, {data: 1});
    }

    function watch() {
        const slots = document.querySelectorAll('[data-lazy-seen]');
        for (let i = 0; i < slots.length; i++) {
            const el = slots[i];
            if (el.__lazyWatched) { continue; }
            el.__lazyWatched = true;
            if (observer) { observer.observe(el); } else { mark(el); }
        }
    }

    if ('IntersectionObserver' in window) {
        observer = new IntersectionObserver(function (entries) {
            entries.forEach(function (entry) {
                if (entry.isIntersecting) {
                    mark(entry.target);
                    observer.unobserve(entry.target);
                }
            });
        }, {rootMargin: MARGIN});
    }
    // Dash renders a page after this script runs, and again on every page switch.
    new MutationObserver(watch).observe(document.documentElement, {childList: true, subtree: true});
    watch();
})();
