/* semantic_map.html: the behaviour (inlined by spcomapgan.viewer.page).
   Draws the semantic map from the JSON in #spco-data on a canvas; hover shows the grid cell
   behind a pixel; a word of the list draws p(word | position). Field meanings: the docstring
   of spcomapgan.viewer.page. window.spcoViewer is the page's small API (used by tests). */
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('spco-data').textContent);
  var W = D.window, S = W.scale, V = D.vocabulary.length, C = D.cells, K = C.top_k;
  var G = D.grid, M = D.map, LEVELS = C.prob_levels, FIRST_CELL = 3;

  function bytesOf(text) {
    var s = text.replace(/-/g, '+').replace(/_/g, '/');
    while (s.length % 4) { s += '='; }
    var bin = atob(s), out = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) { out[i] = bin.charCodeAt(i); }
    return out;
  }
  function uints(text, size) {
    var b = bytesOf(text), view = new DataView(b.buffer), n = b.length / size;
    var out = size === 2 ? new Uint16Array(n) : new Uint32Array(n);
    for (var i = 0; i < n; i++) { out[i] = size === 2 ? view.getUint16(2 * i, true) : view.getUint32(4 * i, true); }
    return out;
  }

  var codes = uints(D.pixels.codes, D.pixels.dtype === 'uint16' ? 2 : 4);
  var probs = uints(C.probs, 2);
  var viridis = bytesOf(D.colours.viridis);
  var nCells = C.index.length;
  var regionById = {};
  D.regions.forEach(function (r) { regionById[r.id] = r; });

  var canvas = document.getElementById('map'), ctx = canvas.getContext('2d');
  var hover = document.getElementById('hover'), hctx = hover.getContext('2d');
  var tip = document.getElementById('tip'), idle = document.getElementById('tip-idle');
  var off = document.createElement('canvas');
  off.width = W.width; off.height = W.height;
  var octx = off.getContext('2d');
  var state = { word: -1, top: 1 };

  function el(tag, text, cls) {
    var e = document.createElement(tag);
    if (text !== undefined && text !== null) { e.textContent = text; }
    if (cls) { e.className = cls; }
    return e;
  }
  function prob(cell, j) { return probs[cell * V + j] / LEVELS; }
  function fmt(p) { return p.toFixed(p < 0.01 && p > 0 ? 3 : 2); }

  /* ---------------------------------------------------------------- drawing */
  function pixelColour(code) {
    if (code === 0) { return D.colours.outside; }
    if (code === 1) { return D.colours.wall; }
    if (code === 2) { return D.colours.unlabelled; }
    var cell = code - FIRST_CELL;
    if (state.word >= 0) {
      var v = Math.min(255, Math.max(0, Math.floor(probs[cell * V + state.word] / state.top * 255)));
      return [viridis[3 * v], viridis[3 * v + 1], viridis[3 * v + 2]];
    }
    var k = C.label[cell];
    return k >= 0 ? D.classes[k].rgb : D.colours.unlabelled;
  }

  function label(x, y, lines, colour) {
    ctx.font = 'bold 12px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.lineJoin = 'round';
    lines.forEach(function (line, i) {
      var yy = y + (i - (lines.length - 1) / 2) * 13;
      ctx.lineWidth = 3;
      ctx.strokeStyle = 'rgba(255,255,255,0.9)';
      ctx.strokeText(line, x, yy);
      ctx.fillStyle = colour;
      ctx.fillText(line, x, yy);
    });
  }

  function centre(r) { return [r.col * S + S / 2, r.row * S + S / 2]; }

  function draw() {
    var img = octx.createImageData(W.width, W.height), px = img.data;
    for (var i = 0; i < codes.length; i++) {
      var c = pixelColour(codes[i]);
      px[4 * i] = c[0]; px[4 * i + 1] = c[1]; px[4 * i + 2] = c[2]; px[4 * i + 3] = 255;
    }
    octx.putImageData(img, 0, 0);
    ctx.imageSmoothingEnabled = false;
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    ctx.drawImage(off, 0, 0, W.width * S, W.height * S);
    if (state.word < 0) {
      D.regions.forEach(function (r) {
        if (!r.listed) { return; }
        var lines = [r.id + ' ' + (r['class'] || '?')];
        if (r.place_name && r.place_name !== r['class']) { lines.push('\u201c' + r.place_name + '\u201d'); }
        var p = centre(r);
        label(p[0], p[1], lines, '#111');
      });
    } else {
      D.where[state.word].forEach(function (pair) {
        var r = regionById[pair[0]], p = centre(r);
        ctx.strokeStyle = '#e00000';
        ctx.lineWidth = 2;
        ctx.beginPath();
        ctx.moveTo(p[0] - 7, p[1]); ctx.lineTo(p[0] + 7, p[1]);
        ctx.moveTo(p[0], p[1] - 7); ctx.lineTo(p[0], p[1] + 7);
        ctx.stroke();
        label(p[0] + 14, p[1] - 8, [String(r.id)], '#e00000');
      });
    }
    canvas.setAttribute('data-word', state.word >= 0 ? D.vocabulary[state.word] : '');
    document.body.classList.toggle('word-view', state.word >= 0);
  }

  function drawRamp() {
    var ramp = document.getElementById('ramp'), rctx = ramp.getContext('2d');
    var img = rctx.createImageData(256, 12);
    for (var y = 0; y < 12; y++) {
      for (var x = 0; x < 256; x++) {
        var o = 4 * (y * 256 + x);
        img.data[o] = viridis[3 * x]; img.data[o + 1] = viridis[3 * x + 1]; img.data[o + 2] = viridis[3 * x + 2];
        img.data[o + 3] = 255;
      }
    }
    rctx.putImageData(img, 0, 0);
  }

  /* ---------------------------------------------------------------- hover */
  function world(mapRow, mapCol) {
    var mx = (mapCol + 0.5) * M.resolution, my = (M.height - 1 - mapRow + 0.5) * M.resolution;
    var c = Math.cos(M.origin[2]), s = Math.sin(M.origin[2]);
    return [M.origin[0] + c * mx - s * my, M.origin[1] + s * mx + c * my];
  }

  /* where the answer at a position comes from, as SemanticMap.provenance_at: a name heard within
     the naming gate of the nearest hearing (equally near hearings pooled), else the map's */
  var HR = D.hearings;
  function provenance(x, y) {
    var n = HR.xy.length, dmin = Infinity, d = [], i, j;
    for (i = 0; i < n; i++) {
      var dx = x - HR.xy[i][0], dy = y - HR.xy[i][1];
      d.push(Math.sqrt(dx * dx + dy * dy));
      if (d[i] < dmin) { dmin = d[i]; }
    }
    if (!n) { return { heard: false, dist: Infinity, names: [] }; }
    var sh = HR.names.map(function () { return 0; }), total = 0, best = 0, reach = 0, top = [];
    for (i = 0; i < n; i++) {
      if (d[i] <= dmin + HR.pool_m) {
        for (j = 0; j < sh.length; j++) { sh[j] += HR.shares[i][j]; total += HR.shares[i][j]; }
      }
    }
    for (j = 0; j < sh.length; j++) { sh[j] /= total; best = Math.max(best, sh[j]); }
    for (j = 0; j < sh.length; j++) {
      if (sh[j] >= best - 1e-9) {
        top.push(HR.names[j]);
        if (HR.gates_m.length) { reach = Math.max(reach, HR.gates_m[j]); }
      }
    }
    return { heard: HR.gates_m.length > 0 && dmin <= reach, dist: dmin, names: top };
  }

  function provenanceLine(xy) {
    var p = provenance(xy[0], xy[1]), quoted = p.names.map(function (w) { return '\u201c' + w + '\u201d'; });
    var text = p.heard ? 'heard here: ' + quoted.join(' / ') + ', ' + p.dist.toFixed(2) + ' m away'
      : isFinite(p.dist) ? 'the map\u2019s answer: the nearest place name heard is ' + p.dist.toFixed(2) + ' m away'
        : 'the map\u2019s answer: no place name was heard';
    var line = el('div', text, p.heard ? 'heard' : 'inferred');
    line.id = 'tip-heard';
    line.setAttribute('data-heard', p.heard ? 'heard' : 'map');
    line.setAttribute('data-heard-m', isFinite(p.dist) ? p.dist.toFixed(4) : '');
    return line;
  }

  function wordTable(cell) {
    var table = el('table'), shown = {};
    table.id = 'tip-words';
    var best = prob(cell, C.top[cell * K]);
    function row(j) {
      var p = prob(cell, j), tr = el('tr'), bar = el('span');
      tr.setAttribute('data-word', D.vocabulary[j]);
      if (j === state.word) { tr.className = 'chosen'; }
      tr.appendChild(el('td', D.vocabulary[j], 'w'));
      tr.appendChild(el('td', fmt(p), 'p'));
      bar.style.width = (best > 0 ? Math.round(100 * p / best) : 0) + '%';
      var td = el('td', null, 'bar');
      td.appendChild(bar);
      tr.appendChild(td);
      table.appendChild(tr);
      shown[j] = true;
    }
    for (var t = 0; t < K; t++) { row(C.top[cell * K + t]); }
    if (state.word >= 0 && !shown[state.word]) { row(state.word); }
    return table;
  }

  function showPixel(row, col) {
    hctx.clearRect(0, 0, hover.width, hover.height);
    if (row < 0 || col < 0 || row >= W.height || col >= W.width) { hideTip(); return; }
    var mapRow = W.row0 + row, mapCol = W.col0 + col, xy = world(mapRow, mapCol);
    var code = codes[row * W.width + col];
    tip.textContent = '';
    var pos = el('div', 'x ' + xy[0].toFixed(2) + ' m, y ' + xy[1].toFixed(2) + ' m', 'pos');
    pos.id = 'tip-pos';
    tip.appendChild(pos);
    tip.setAttribute('data-row', String(mapRow));
    tip.setAttribute('data-col', String(mapCol));
    if (code < FIRST_CELL) {
      tip.appendChild(el('div', code === 1 ? 'wall' : code === 0 ? 'outside the home' : 'free, no label', 'sub'));
      tip.setAttribute('data-cell', '');
    } else {
      var cell = code - FIRST_CELL, flat = C.index[cell], gi = Math.floor(flat / G.size), gj = flat % G.size;
      var k = C.label[cell], name = D.place_names[C.name[cell]], reg = C.region[cell];
      var sub = el('div', 'cell (' + gi + ', ' + gj + ')' + (reg > 0 ? ' \u00b7 region ' + reg : ''), 'sub');
      sub.id = 'tip-cell';
      tip.appendChild(sub);
      var cls = el('div', (k >= 0 ? D.classes[k].name : 'no class') + (name ? ' \u00b7 \u201c' + name + '\u201d' : ''));
      cls.id = 'tip-class';
      tip.appendChild(cls);
      tip.appendChild(provenanceLine(xy));
      var e = C.entropy[cell];
      var ent = el('div', 'entropy ' + (e === null ? 'n/a' : e.toFixed(3)) + ' nats');
      ent.id = 'tip-entropy';
      tip.appendChild(ent);
      tip.appendChild(wordTable(cell));
      tip.setAttribute('data-cell', String(flat));
      var r0 = (G.row0 + gi * G.block - W.row0) * S, c0 = (G.col0 + gj * G.block - W.col0) * S;
      hctx.lineWidth = 2;
      hctx.strokeStyle = '#000';
      hctx.strokeRect(c0 + 1, r0 + 1, G.block * S - 2, G.block * S - 2);
      hctx.lineWidth = 1;
      hctx.strokeStyle = '#fff';
      hctx.strokeRect(c0 + 2.5, r0 + 2.5, G.block * S - 5, G.block * S - 5);
    }
    var cx = col * S + S / 2, cy = row * S + S / 2;
    [['#fff', 4], ['#e00000', 2]].forEach(function (pen) {
      hctx.strokeStyle = pen[0];
      hctx.lineWidth = pen[1];
      hctx.beginPath();
      hctx.moveTo(cx - 12, cy); hctx.lineTo(cx - 4, cy); hctx.moveTo(cx + 4, cy); hctx.lineTo(cx + 12, cy);
      hctx.moveTo(cx, cy - 12); hctx.lineTo(cx, cy - 4); hctx.moveTo(cx, cy + 4); hctx.lineTo(cx, cy + 12);
      hctx.stroke();
    });
    tip.hidden = false;
    idle.hidden = true;
  }

  function hideTip() {
    tip.hidden = true;
    idle.hidden = false;
    hctx.clearRect(0, 0, hover.width, hover.height);
  }

  canvas.addEventListener('mousemove', function (ev) {
    var rect = canvas.getBoundingClientRect();
    var col = Math.floor((ev.clientX - rect.left) * canvas.width / rect.width / S);
    var row = Math.floor((ev.clientY - rect.top) * canvas.height / rect.height / S);
    showPixel(row, col);
  });
  canvas.addEventListener('mouseleave', hideTip);

  /* ---------------------------------------------------------------- words */
  var where = document.getElementById('where'), bar = document.getElementById('colourbar');

  function regionTable(head, rows) {
    var table = el('table'), tr = el('tr');
    head.forEach(function (h) { tr.appendChild(el('th', h)); });
    table.appendChild(tr);
    rows.forEach(function (cells) {
      var r = el('tr');
      cells.forEach(function (c, i) { r.appendChild(el('td', c, i === cells.length - 1 ? 'p' : '')); });
      table.appendChild(r);
    });
    return table;
  }

  function showWhere() {
    where.textContent = '';
    if (state.word < 0) {
      where.appendChild(el('h2', 'Regions'));
      var listed = D.regions.filter(function (r) { return r.listed; });
      where.appendChild(regionTable(['region', 'class', 'place name', 'm\u00b2'], listed.map(function (r) {
        return [String(r.id), r['class'] || '\u2014', r.place_name || '\u2014', r.area_m2.toFixed(2)];
      })));
      bar.hidden = true;
      return;
    }
    var w = D.vocabulary[state.word];
    var h = el('h2', 'p(' + w + ' | position)');
    h.id = 'where-title';
    where.appendChild(h);
    where.appendChild(el('div', 'most probable in:'));
    var t = regionTable(['region', 'class', 'place name', 'p'], D.where[state.word].map(function (pair) {
      var r = regionById[pair[0]];
      return [String(r.id), r['class'] || '\u2014', r.place_name || '\u2014', fmt(pair[1])];
    }));
    t.id = 'where-regions';
    where.appendChild(t);
    document.getElementById('ramp-max').textContent = (state.top / LEVELS).toPrecision(3);
    bar.hidden = false;
  }

  function chooseWord(word) {
    var j = word ? D.vocabulary.indexOf(word) : -1;
    if (word && j < 0) { throw new Error('not in the session vocabulary: ' + word); }
    state.word = j;
    state.top = 1;
    if (j >= 0) {
      for (var c = 0; c < nCells; c++) { state.top = Math.max(state.top, probs[c * V + j]); }
    }
    Array.prototype.forEach.call(document.querySelectorAll('#words button'), function (b) {
      b.setAttribute('aria-pressed', b.getAttribute('data-word') === (word || '') ? 'true' : 'false');
    });
    draw();
    showWhere();
    if (!tip.hidden) { showPixel(Number(tip.getAttribute('data-row')) - W.row0, Number(tip.getAttribute('data-col')) - W.col0); }
  }

  document.getElementById('words').addEventListener('click', function (ev) {
    var b = ev.target.closest('button');
    if (b) { chooseWord(b.getAttribute('data-word')); }
  });

  /* ---------------------------------------------------------------- start */
  drawRamp();
  draw();
  showWhere();
  window.spcoViewer = {
    ready: true,
    chooseWord: chooseWord,
    word: function () { return state.word >= 0 ? D.vocabulary[state.word] : ''; },
    /* the viewport point (CSS px) of map pixel (row, col)'s centre */
    clientPoint: function (mapRow, mapCol) {
      var rect = canvas.getBoundingClientRect();
      return { x: rect.left + ((mapCol - W.col0) * S + S / 2) * rect.width / canvas.width,
               y: rect.top + ((mapRow - W.row0) * S + S / 2) * rect.height / canvas.height };
    },
    hoverPixel: function (mapRow, mapCol) { showPixel(mapRow - W.row0, mapCol - W.col0); },
    /* the map pixel [row, col] holding map-frame point (x, y) metres */
    pixelOf: function (x, y) {
      var dx = x - M.origin[0], dy = y - M.origin[1], c = Math.cos(M.origin[2]), s = Math.sin(M.origin[2]);
      var mx = c * dx + s * dy, my = -s * dx + c * dy;
      return [M.height - 1 - Math.floor(my / M.resolution), Math.floor(mx / M.resolution)];
    },
    /* the page's content box (CSS px), for a screenshot without the empty margin */
    contentBox: function () {
      var right = 0, bottom = 0;
      ['#mapbox', 'aside'].forEach(function (q) {
        var r = document.querySelector(q).getBoundingClientRect();
        right = Math.max(right, r.right);
        bottom = Math.max(bottom, r.bottom);
      });
      return { x: 0, y: 0, width: Math.ceil(right + 16), height: Math.ceil(bottom + 12) };
    },
    /* the colour [r, g, b] map pixel (row, col) is drawn in (the map layer, under the labels) */
    colourAt: function (mapRow, mapCol) {
      var d = octx.getImageData(mapCol - W.col0, mapRow - W.row0, 1, 1).data;
      return [d[0], d[1], d[2]];
    }
  };
}());
