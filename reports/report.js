// Draws every chart of an adaptbench page: the Vega-Lite specifications inlined in #adb-specs go
// into the <div data-chart="N"> placeholders. window.adbReport records the outcome
// (total, rendered, failed, errors, done: a promise) for readers and for the browser test.
(function () {
  'use strict';
  var specs = JSON.parse(document.getElementById('adb-specs').textContent);
  var state = {total: specs.length, rendered: 0, failed: 0, errors: []};
  window.adbReport = state;
  var options = {
    renderer: 'svg',
    actions: {export: true, source: false, compiled: false, editor: false},
  };
  var jobs = [];
  document.querySelectorAll('[data-chart]').forEach(function (el) {
    var spec = specs[Number(el.dataset.chart)];
    jobs.push(vegaEmbed(el, spec, options).then(function () {
      state.rendered += 1;
      el.dataset.rendered = 'true';
    }, function (err) {
      state.failed += 1;
      state.errors.push('chart ' + el.dataset.chart + ': ' + err);
      el.classList.add('failed');
      el.textContent = 'This chart could not be drawn: ' + err;
      console.error('adaptbench chart ' + el.dataset.chart + ':', err);
    }));
  });
  state.done = Promise.all(jobs).then(function () {
    document.body.dataset.charts = state.failed ? 'failed' : 'done';
  });

  // tables with class "sortable": a click on a header cell sorts by that column
  document.querySelectorAll('table.sortable').forEach(function (table) {
    var heads = table.querySelectorAll('thead th');
    heads.forEach(function (th, col) {
      th.addEventListener('click', function () {
        var body = table.tBodies[0];
        var rows = Array.prototype.slice.call(body.rows);
        var dir = th.dataset.dir === 'asc' ? -1 : 1;
        heads.forEach(function (h) { delete h.dataset.dir; });
        th.dataset.dir = dir > 0 ? 'asc' : 'desc';
        var key = function (row) {
          var cell = row.cells[col];
          var v = cell ? (cell.dataset.sort !== undefined ? cell.dataset.sort : cell.textContent) : '';
          var x = parseFloat(v);
          return isNaN(x) ? v : x;
        };
        rows.sort(function (a, b) {
          var ka = key(a), kb = key(b);
          if (typeof ka === 'number' && typeof kb === 'number') return dir * (ka - kb);
          return dir * String(ka).localeCompare(String(kb));
        });
        rows.forEach(function (r) { body.appendChild(r); });
      });
    });
  });
})();
