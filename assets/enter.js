/* Enter applies a typed value, everywhere.
 *
 * dcc.Input boxes with debounce=True already apply on Enter (and the others as they are typed).
 * A Dash 4 dcc.Slider's own number box applies only when it loses focus (its onBlur), so Enter in
 * one does what leaving it does, and gives the focus back to the box so typing can go on.
 */
(function () {
    'use strict';
    document.addEventListener('keydown', function (event) {
        const box = event.target;
        if (event.key !== 'Enter' || event.isComposing || !(box instanceof HTMLInputElement)
                || !box.classList.contains('dash-range-slider-input')) {
            return;
        }
        event.preventDefault();
        box.blur();   // the slider's own commit: snaps to its step and bounds, sets its value
        box.focus();
    }, true);
}());
