#!/usr/bin/env python3
"""glcave GL generator: Khronos gl.xml + semantics.txt -> the shim's wrappers and encoder, the
slave's decoder and dispatcher, command ids and metadata, and docs/gl-coverage.md.

Standard library only. Usage:
  glgen.py --registry gl.xml --semantics semantics.txt --out DIR [--coverage FILE]
Fails (exit 1, one line per problem) when semantics.txt names a command or parameter that
gl.xml does not have, or when a rule is malformed.
"""
import argparse
import fnmatch
import re
import sys
import xml.etree.ElementTree as ET
import zlib


# Master-only commands after which GL lets another context see this one's work: their
# wrappers publish the calling thread's buffered records (netdriver/recorder.cpp).
SYNC_POINTS = {'glFinish', 'glFenceSync', 'glClientWaitSync', 'glWaitSync'}
# A cheap master (GLCAVE_CHEAP=1) runs no draws, so its query results are not the program's
# scene: the wrappers tell cheap_master.cpp each query's target (glBeginQuery*,
# glCreateQueries) and let it answer result reads into the program's memory.
CHEAP_QUERY_BEGINS = {'glBeginQuery', 'glBeginQueryIndexed'}
CHEAP_QUERY_READS = {'glGetQueryObjectiv', 'glGetQueryObjectuiv', 'glGetQueryObjecti64v',
                     'glGetQueryObjectui64v'}


def wide(expr, params):
    """A size expression of the semantics file (`count*4`, `n`) with each parameter name
    widened to int64_t: `count*16` of a GLsizei must not overflow int before nonNegative()
    sees it (a huge count would wrap to a small size and pass the decoder's checks)."""
    if '(' in expr:  # a size function: it takes the parameters at their own types
        return expr
    names = {q.name for q in params}
    return re.sub(r'(?<![\w:.])([A-Za-z_]\w*)\b(?!\s*\()',
                  lambda m: 'static_cast<int64_t>(%s)' % m.group(1) if m.group(1) in names else m.group(1),
                  expr)

# GL scalar types: C type, wire size, ByteWriter/ByteReader method, cast for the writer.
TYPES = {
    'GLenum': ('unsigned int', 4, 'u32'),
    'GLboolean': ('unsigned char', 1, 'u8'),
    'GLbitfield': ('unsigned int', 4, 'u32'),
    'GLbyte': ('signed char', 1, 'u8'),
    'GLubyte': ('unsigned char', 1, 'u8'),
    'GLshort': ('short', 2, 'u16'),
    'GLushort': ('unsigned short', 2, 'u16'),
    'GLint': ('int', 4, 'u32'),
    'GLuint': ('unsigned int', 4, 'u32'),
    'GLsizei': ('int', 4, 'u32'),
    'GLfloat': ('float', 4, 'f32'),
    'GLdouble': ('double', 8, 'f64'),
    'GLchar': ('char', 1, 'u8'),
    'GLintptr': ('long', 8, 'u64'),
    'GLsizeiptr': ('long', 8, 'u64'),
    'GLint64': ('long', 8, 'u64'),
    'GLuint64': ('unsigned long', 8, 'u64'),
    'GLhalf': ('unsigned short', 2, 'u16'),
    'GLfixed': ('int', 4, 'u32'),
    'GLsync': ('struct __GLsync*', 0, None),
    'GLDEBUGPROC': ('void (*)(GLenum, GLenum, GLuint, GLenum, GLsizei, const GLchar*, const void*)', 0, None),
}
# Extension spellings of core types (same size and meaning on LP64 Linux), for checking that
# an extension command aliasing a core one has the core one's signature.
CANON = {'GLsizeiptrARB': 'GLsizeiptr', 'GLintptrARB': 'GLintptr', 'GLcharARB': 'GLchar',
         'GLhandleARB': 'GLuint', 'GLhalfNV': 'GLhalf', 'GLint64EXT': 'GLint64',
         'GLuint64EXT': 'GLuint64', 'GLclampf': 'GLfloat', 'GLclampd': 'GLdouble',
         'GLclampx': 'GLfixed'}
DRAW_KEYS = ('mode', 'first', 'count', 'type', 'indices', 'instances', 'basevertex', 'start', 'end',
             'firsts', 'counts', 'drawcount', 'indirect', 'multiindices', 'basevertices',
             'stride', 'countoffset', 'maxdrawcount')
KINDS = ['texture', 'buffer', 'program', 'shader', 'list', 'framebuffer', 'renderbuffer',
         'sampler', 'vertexarray', 'transformfeedback', 'pipeline', 'query']
PTR_RULES = {'vec': 0, 'count': -1, 'bytes': -1, 'unpack': -1, 'pixels': 5, 'string': 0,
             'strings': 2, 'attrib': 1, 'indices': 2, 'multiindices': 3, 'indirect': 3,
             'querybuffer': 0}


class Fail(Exception):
    pass


class Param:
    def __init__(self, el):
        self.name = el.find('name').text
        pt = el.find('ptype')
        self.base = pt.text if pt is not None else 'void'
        text = ''.join(el.itertext()).strip()
        self.ctext = text[: text.rfind(self.name)].strip()  # type as written
        self.pointer = '*' in self.ctext
        self.const = self.ctext.startswith('const')
        self.len = el.get('len')

    def decl(self):
        return '%s %s' % (self.ctext, self.name)


class Command:
    def __init__(self, el):
        proto = el.find('proto')
        self.name = proto.find('name').text
        text = ''.join(proto.itertext()).strip()
        self.ret = text[: text.rfind(self.name)].strip()
        self.params = [Param(p) for p in el.findall('param')]
        self.versions = []
        self.klass = None
        self.reason = ''
        self.rules = {}   # param -> (rule, args)
        self.names = {}   # scalar param -> kind
        self.imagenames = {}  # scalar param -> its target param (texture, or renderbuffer)
        self.stream = False  # semantics 'stream': streamed although a 'local' glob matches
        self.life = None  # (op, kind, args)
        alias = el.find('alias')
        self.alias = alias.get('name') if alias is not None else None
        self.hook = False  # semantics 'hook': a hand-written function records it
        self.draw = None   # semantics 'draw': {key: param} for prepareDraw
        self.raster = False  # semantics 'raster': not executed on a cheap master (GLCAVE_CHEAP)
        self.uniform = None  # semantics 'uniform': the GLint uniform location parameter
        self.notes = []      # semantics 'replaynote': (param, replayer method) after the call

    def param(self, n):
        for p in self.params:
            if p.name == n:
                return p
        return None


def signature(c):
    def one(base, ctext):
        return (CANON.get(base, base), ctext.count('*'))
    return [one(c.ret.replace('const', '').replace('*', '').strip(), c.ret)] + \
        [one(p.base, p.ctext) for p in c.params]


def load(registry):
    root = ET.parse(registry).getroot()
    allc = {}
    for el in root.findall('commands/command'):
        c = Command(el)
        allc[c.name] = c
    wanted = {}
    for f in root.findall('feature'):
        api, num = f.get('api'), f.get('number')
        if api == 'gl':
            tag = 'GL %s' % num
        elif api == 'gles2':
            tag = 'GLES %s' % num
        else:
            continue
        for req in f.findall('require'):
            for c in req.findall('command'):
                n = c.get('name')
                wanted.setdefault(n, allc[n]).versions.append(tag)
    return allc, wanted


def extensions(allc, cmds, explicit):
    """Extension commands that stand for a command of the model: gl.xml's alias attribute
    (followed through chains) plus semantics.txt's explicit 'alias' lines. Returns
    ({ext name: core name}, {ext name: why it is left out})."""
    out, left = {}, {}
    for n, c in allc.items():
        if n in cmds:
            continue
        target, seen = explicit.get(n, c.alias), set()
        while target and target not in cmds and target not in seen and target in allc:
            seen.add(target)
            target = allc[target].alias
        if not target or target not in cmds:
            continue
        if signature(c) != signature(cmds[target]):
            left[n] = 'signature differs from %s' % target
            continue
        out[n] = target
    return out, left


def parse_semantics(path, allc, cmds):
    errors = []
    lines = open(path).read().split('\n')

    def match(pattern, where, need_in_set=False):
        names = sorted(n for n in allc if fnmatch.fnmatchcase(n, pattern))
        if not names:
            errors.append('%s: "%s" names no command of gl.xml' % (where, pattern))
        return [n for n in names if n in cmds]

    local, unsup, explicit = set(), set(), {}
    for no, raw in enumerate(lines, 1):
        line = raw.split('#', 1)[0].split()
        if not line:
            continue
        where = '%s:%d' % (path, no)
        d, a = line[0], line[1:]
        try:
            if d in ('local', 'unsupported'):
                if not a:
                    raise Fail('%s: %s needs commands' % (where, d))
                for pat in a:
                    (local if d == 'local' else unsup).update(match(pat, where))
            elif d == 'name':
                if len(a) < 2 or a[0] not in KINDS:
                    raise Fail('%s: name KIND PARAM [COMMAND...], KIND one of %s' % (where, ' '.join(KINDS)))
                targets = []
                for pat in a[2:]:
                    targets += match(pat, where)
                if len(a) == 2:
                    targets = list(cmds)
                hit = False
                for n in targets:
                    p = cmds[n].param(a[1])
                    if p and not p.pointer and p.base == 'GLuint':
                        cmds[n].names[a[1]] = a[0]
                        hit = True
                if not hit:
                    raise Fail('%s: no matched command has a GLuint parameter "%s"' % (where, a[1]))
            elif d == 'imagename':
                if len(a) < 3:
                    raise Fail('%s: imagename PARAM TARGET COMMAND...' % where)
                hit = False
                for pat in a[2:]:
                    for n in match(pat, where):
                        p, t = cmds[n].param(a[0]), cmds[n].param(a[1])
                        if p and not p.pointer and p.base == 'GLuint' and t and not t.pointer and t.base == 'GLenum':
                            cmds[n].imagenames[a[0]] = a[1]
                            hit = True
                if not hit:
                    raise Fail('%s: no matched command has a GLuint "%s" and a GLenum "%s"' % (where, a[0], a[1]))
            elif d == 'stream':
                if not a:
                    raise Fail('%s: stream needs commands' % where)
                for pat in a:
                    for n in match(pat, where):
                        cmds[n].stream = True
            elif d in ('gen', 'create', 'createrange', 'delete', 'deleteone', 'deleterange'):
                want = {'gen': 4, 'create': 2, 'createrange': 3, 'delete': 4, 'deleteone': 3, 'deleterange': 4}[d]
                if len(a) != want or a[0] not in KINDS:
                    raise Fail('%s: %s takes %d fields (KIND first, one of %s)' % (where, d, want, ' '.join(KINDS)))
                if a[1] not in allc:
                    raise Fail('%s: "%s" names no command of gl.xml' % (where, a[1]))
                c = allc[a[1]]
                for pn in a[2:]:
                    if not c.param(pn):
                        raise Fail('%s: %s has no parameter "%s"' % (where, c.name, pn))
                c.life = (d, a[0], a[2:])
            elif d == 'size':
                if len(a) < 3 or a[2] not in PTR_RULES:
                    raise Fail('%s: size COMMAND PARAM RULE..., RULE one of %s' % (where, ' '.join(PTR_RULES)))
                rule, args = a[2], a[3:]
                nargs = PTR_RULES[rule]
                if nargs >= 0 and len(args) != nargs:
                    raise Fail('%s: rule %s takes %d arguments' % (where, rule, nargs))
                if nargs < 0 and not args:
                    raise Fail('%s: rule %s needs an expression' % (where, rule))
                hit = False
                for n in match(a[0], where):
                    p = cmds[n].param(a[1])
                    if not p or not p.pointer:
                        continue
                    if rule == 'vec':
                        m = re.search(r'(\d)N?(b|s|i|f|d|ub|us|ui|i64|ui64|x|h)v$', n)
                        if not m:
                            raise Fail('%s: rule vec: no element count in the name %s' % (where, n))
                        args = [m.group(1)]
                    if p.name in cmds[n].rules:
                        raise Fail('%s: %s %s has a rule already' % (where, n, p.name))
                    if rule == 'multiindices':
                        # COUNTS TYPE DRAWCOUNT name parameters: the decoder reads them by name.
                        for pn in args:
                            if not cmds[n].param(pn):
                                raise Fail('%s: rule multiindices: %s has no parameter "%s"' % (where, n, pn))
                    if rule == 'indirect':
                        # BYTES (one command's size) DRAWCOUNT STRIDE: integers or parameters.
                        for pn in args:
                            if not re.match(r'^\d+$', pn) and not cmds[n].param(pn):
                                raise Fail('%s: rule indirect: %s has no parameter "%s"' % (where, n, pn))
                    cmds[n].rules[p.name] = (rule, args if rule != 'vec' else [m.group(1)])
                    hit = True
                if not hit:
                    raise Fail('%s: no command matching "%s" has a pointer parameter "%s"' % (where, a[0], a[1]))
            elif d == 'alias':
                if len(a) != 2:
                    raise Fail('%s: alias EXTENSION_COMMAND CORE_COMMAND' % where)
                if a[0] not in allc or a[0] in cmds:
                    raise Fail('%s: "%s" is not an extension command of gl.xml' % (where, a[0]))
                if a[1] not in cmds:
                    raise Fail('%s: "%s" is not a command of the model' % (where, a[1]))
                explicit[a[0]] = a[1]
            elif d == 'hook':
                if not a:
                    raise Fail('%s: hook needs commands' % where)
                for pat in a:
                    for n in match(pat, where):
                        cmds[n].hook = True
            elif d == 'uniform':
                if len(a) < 2:
                    raise Fail('%s: uniform PARAM COMMAND...' % where)
                hit = False
                for pat in a[1:]:
                    for n in match(pat, where):
                        q = cmds[n].param(a[0])
                        if q and not q.pointer and q.base == 'GLint':
                            cmds[n].uniform = a[0]
                            hit = True
                if not hit:
                    raise Fail('%s: no matched command has a GLint parameter "%s"' % (where, a[0]))
            elif d == 'replaynote':
                if len(a) != 3 or not re.match(r'^[a-zA-Z_]\w*$', a[2]):
                    raise Fail('%s: replaynote COMMAND PARAM METHOD' % where)
                if a[0] not in cmds or not cmds[a[0]].param(a[1]):
                    raise Fail('%s: %s is no command of the model with a parameter "%s"' % (where, a[0], a[1]))
                cmds[a[0]].notes.append((a[1], a[2]))
            elif d == 'raster':
                if not a:
                    raise Fail('%s: raster needs commands' % where)
                for pat in a:
                    for n in match(pat, where):
                        if cmds[n].ret != 'void':
                            raise Fail('%s: raster: %s returns %s' % (where, n, cmds[n].ret))
                        cmds[n].raster = True
            elif d == 'draw':
                if len(a) < 2:
                    raise Fail('%s: draw COMMAND KEY=PARAM...' % where)
                targets = match(a[0], where)
                keys = {}
                for kv in a[1:]:
                    k, _, v = kv.partition('=')
                    if k not in DRAW_KEYS or not v:
                        raise Fail('%s: draw: "%s" is not KEY=PARAM, KEY one of %s' % (where, kv, ' '.join(DRAW_KEYS)))
                    keys[k] = v
                for n in targets:
                    for k, v in keys.items():
                        if not cmds[n].param(v):
                            raise Fail('%s: %s has no parameter "%s"' % (where, n, v))
                    cmds[n].draw = keys
            else:
                raise Fail('%s: unknown directive "%s"' % (where, d))
        except Fail as e:
            errors.append(str(e))
    return local, unsup, explicit, errors


def classify(cmds, local, unsup):
    for c in cmds.values():
        life = c.life[0] if c.life else None
        if c.hook:
            c.klass, c.reason = 'streamed', 'hand-written hook (netdriver/buffer_maps.cpp)'
        elif c.name in unsup:
            c.klass, c.reason = 'unsupported', 'semantics: never streamed'
        elif c.name in local and not c.stream:
            c.klass, c.reason = 'local', 'query or master-only'
        elif c.ret != 'void' and life not in ('create', 'createrange'):
            c.klass, c.reason = 'unsupported', 'returns %s' % c.ret
        else:
            c.klass = 'streamed'
            consumed = set(r[1][1] for r in c.rules.values() if r[0] == 'strings')
            for p in c.params:
                if p.name in consumed:
                    continue
                if p.base in ('GLsync', 'GLDEBUGPROC'):
                    c.klass, c.reason = 'unsupported', 'parameter %s of type %s' % (p.name, p.base)
                    break
                if p.base not in TYPES and not (p.base == 'void' and p.pointer):
                    raise Fail('glgen: %s: unknown type %s of parameter %s' % (c.name, p.base, p.name))
                if p.pointer:
                    handled = p.name in c.rules or (c.life and c.life[0] in ('gen', 'delete') and c.life[2][1] == p.name)
                    if not handled:
                        c.klass, c.reason = 'unsupported', 'no size rule for %s (%s)' % (p.name, p.len or 'no len')
                        break
                    if p.ctext.count('*') > 1 and c.rules.get(p.name, ('',))[0] not in ('strings', 'multiindices'):
                        c.klass, c.reason = 'unsupported', 'pointer to pointers %s' % p.name
                        break
            if c.klass == 'streamed' and c.ret not in ('void', 'GLuint'):
                c.klass, c.reason = 'unsupported', 'returns %s' % c.ret


def model_hash(ids):
    return zlib.crc32(('\n'.join(ids)).encode()) & 0xFFFFFFFF


def pfn(c):
    return 'PFN_%s' % c.name


def typedefs():
    out = []
    for t, (ct, _, _) in TYPES.items():
        if t == 'GLDEBUGPROC':
            continue
        out.append('typedef %s %s;' % (ct, t))
    out.append('typedef void GLvoid;')
    out.append('typedef void (*GLDEBUGPROC)(GLenum, GLenum, GLuint, GLenum, GLsizei, const GLchar*, const void*);')
    return '\n'.join(out)


HDR = '// Generated by netdriver/gen/glgen.py from gl.xml and semantics.txt. Do not edit.\n'


def emit_model(out, ids, cmds, h, exts):
    lines = [HDR, '#pragma once', '#include <cstdint>', '#include <cstddef>', '',
             '// GL types as gl.xml defines them on LP64 Linux (no GL header is included).',
             'extern "C" {', typedefs()]
    for n in ids:
        c = cmds[n]
        lines.append('typedef %s (*%s)(%s);' % (c.ret, pfn(c), ', '.join(p.decl() for p in c.params) or 'void'))
    lines += ['}', '', 'namespace glcave::gl {', '',
              'enum class Class : uint8_t { kStreamed = 0, kLocal = 1, kUnsupported = 2 };',
              'struct CommandInfo {', '  const char* name;', '  Class klass;', '  const char* reason;', '};',
              '// Command ids: 1..kCommandCount, the registry commands sorted by name.',
              'inline constexpr uint16_t kCommandCount = %d;' % len(ids),
              '// CRC-32 of the sorted command names: both ends must agree on it.',
              'inline constexpr uint32_t kModelHash = 0x%08Xu;' % h,
              'extern const CommandInfo kCommands[kCommandCount + 1];  // [0] is unused',
              '// The id of a command name, 0 when unknown.',
              'uint16_t commandId(const char* name);',
              '// Extension commands that stand for a command of the model (gl.xml alias, or',
              '// semantics.txt alias): 1..kExtCount, sorted by name. The shim records them as their',
              '// command; they have no id of their own on the wire.',
              'struct ExtCommand {', '  const char* name;', '  uint16_t command;', '};',
              'inline constexpr uint16_t kExtCount = %d;' % len(exts),
              'extern const ExtCommand kExtCommands[kExtCount + 1];  // [0] is unused',
              '// The index of an extension command name in kExtCommands, 0 when unknown.',
              'uint16_t extCommandIndex(const char* name);',
              '// The wire layout of each streamed command\'s record body, for readers that look at',
              '// parameters without replaying (netdriver/journal.cpp). `params`: one letter per',
              '// field in order: b u8, h u16, i u32, q u64, f f32, d f64, p pointer (tagged bytes or',
              '// offset), s strings (as many as the field `strings_count` says), r the u32 name a',
              '// create command returned. `names`: per field the object kind its value names',
              '// (a letter \'a\' + the index in kKindNames) or \'-\'. `life`: 0, or g gen, c create,',
              '// n createrange, d delete, o deleteone, e deleterange with `life_kind` and the fields',
              '// `life_a` (count / first / param) and `life_b` (array / range). `raster`: semantics',
              '// `raster` (draws, clears).',
              'struct WireInfo {', '  const char* params;', '  const char* names;', '  int8_t strings_count;',
              '  char life;', '  int8_t life_kind, life_a, life_b;', '  bool raster;', '};',
              'extern const WireInfo kWire[kCommandCount + 1];',
              'inline constexpr const char* kKindNames[] = {%s};' % ', '.join('"%s"' % k for k in KINDS)]
    for i, n in enumerate(ids, 1):
        lines.append('inline constexpr uint16_t k_%s = %d;' % (n, i))
    lines += ['', '}  // namespace glcave::gl', '']
    open(out + '/gl_model.h', 'w').write('\n'.join(lines))
    cpp = [HDR, '#include "gl_model.h"', '#include <cstring>', '', 'namespace glcave::gl {',
           'const CommandInfo kCommands[kCommandCount + 1] = {', '    {"", Class::kUnsupported, ""},']
    k = {'streamed': 'kStreamed', 'local': 'kLocal', 'unsupported': 'kUnsupported'}
    for n in ids:
        c = cmds[n]
        cpp.append('    {"%s", Class::%s, "%s"},' % (n, k[c.klass], c.reason.replace('"', "'")))
    cpp += ['};', 'uint16_t commandId(const char* name) {',
            '  uint16_t lo = 1, hi = kCommandCount;',
            '  while (lo <= hi) {', '    uint16_t mid = static_cast<uint16_t>((lo + hi) / 2);',
            '    int c = std::strcmp(name, kCommands[mid].name);', '    if (c == 0) return mid;',
            '    if (c < 0) hi = static_cast<uint16_t>(mid - 1); else lo = static_cast<uint16_t>(mid + 1);',
            '  }', '  return 0;', '}']
    cpp += ['const WireInfo kWire[kCommandCount + 1] = {', '    {"", "", -1, 0, -1, -1, -1, false},']
    for n in ids:
        cpp.append('    %s,' % wire_info(cmds[n]))
    cpp += ['};']
    cpp += ['const ExtCommand kExtCommands[kExtCount + 1] = {', '    {"", 0},']
    for e, t in exts:
        cpp.append('    {"%s", k_%s},' % (e, t))
    cpp += ['};', 'uint16_t extCommandIndex(const char* name) {',
            '  int lo = 1, hi = kExtCount;',
            '  while (lo <= hi) {', '    int mid = (lo + hi) / 2;',
            '    int c = std::strcmp(name, kExtCommands[mid].name);',
            '    if (c == 0) return static_cast<uint16_t>(mid);',
            '    if (c < 0) hi = mid - 1; else lo = mid + 1;',
            '  }', '  return 0;', '}', '}  // namespace glcave::gl', '']
    open(out + '/gl_model.cpp', 'w').write('\n'.join(cpp))


def wire_info(c):
    """The kWire entry of command c (fields as the wrapper writes them)."""
    if c.klass != 'streamed' or c.hook:
        return '{"", "", -1, 0, -1, -1, -1, false}'
    consumed = set(r[1][1] for r in c.rules.values() if r[0] == 'strings')
    fields, names, index = [], [], {}
    count_field = -1
    for p in c.params:
        if p.name in consumed:
            continue
        index[p.name] = len(fields)
        if not p.pointer:
            w = TYPES[p.base][2]
            fields.append({'u8': 'b', 'u16': 'h', 'u32': 'i', 'u64': 'q', 'f32': 'f', 'f64': 'd'}[w])
        elif c.rules.get(p.name, ('',))[0] == 'strings':
            fields.append('s')
            count_field = index[c.rules[p.name][1][0]]
        else:
            fields.append('p')
        kind = c.names.get(p.name)
        names.append(chr(ord('a') + KINDS.index(kind)) if kind else '-')
    life, kind, a, b = 0, -1, -1, -1
    if c.life:
        op, k, args = c.life
        life = {'gen': 'g', 'create': 'c', 'createrange': 'n', 'delete': 'd', 'deleteone': 'o',
                'deleterange': 'e'}[op]
        kind = KINDS.index(k)
        if op in ('create', 'createrange'):
            fields.append('r')
            names.append('-')
        if op in ('gen', 'delete', 'deleterange'):
            a, b = index[args[0]], index[args[1]]
        elif op in ('createrange', 'deleteone'):
            a = index[args[0]]
    return '{"%s", "%s", %d, %s, %d, %d, %d, %s}' % (
        ''.join(fields), ''.join(names), count_field, "'%s'" % life if life else '0', kind, a, b,
        'true' if c.raster else 'false')


def elem_size(p):
    if p.base == 'void':
        return None
    return 'sizeof(%s)' % p.base


def wrapper_body(c, n, L, real, missing):
    """The body of the wrapper of command c, exported as n (c's own name, or an extension
    command standing for c): real is the expression of the real function, missing the call
    that logs its absence."""
    args = ', '.join(p.name for p in c.params)
    sig = '%s %s(%s)' % (c.ret, n, ', '.join(p.decl() for p in c.params) or 'void')
    isvoid = c.ret == 'void'
    L.append('GLCAVE_EXPORT %s noexcept {' % sig)
    L.append('  auto real_fn = reinterpret_cast<%s>(%s);' % (pfn(c), real))
    L.append('  if (!real_fn) { %s; return%s; }' % (missing, '' if isvoid else ' {}'))
    if c.klass == 'local':
        if c.name in SYNC_POINTS:
            # Another thread may go on from here with this one's work: the thread's buffered
            # records go into the stream first (recorder.cpp, "The small-call path").
            L.append('  publishThreadRecords();')
        L.append('  return real_fn(%s);' % args)
        L.append('}')
        return
    L.append('  Guard guard;')
    L.append('  if (!guard.outer()) return real_fn(%s);' % args)
    if c.hook:
        L.append('  return hook_%s(real_fn%s);' % (c.name, ''.join(', ' + p.name for p in c.params)))
        L.append('}')
        return
    if c.klass == 'unsupported':
        L.append('  unsupportedCall(glcave::gl::k_%s);' % c.name)
        L.append('  return real_fn(%s);' % args)
        L.append('}')
        return
    if c.raster:
        # GLCAVE_CHEAP: the master records and streams the call but does not rasterise it.
        L.append('  if (!cheapMaster()) real_fn(%s);' % args)
    else:
        L.append('  %sreal_fn(%s);' % ('' if isvoid else 'auto result = ', args))
    if c.name in CHEAP_QUERY_BEGINS:
        L.append('  if (cheapMaster()) cheapQueryTarget(target, id);')
    elif c.name == 'glCreateQueries':
        L.append('  if (cheapMaster() && ids)')
        L.append('    for (GLsizei i_ = 0; i_ < n; ++i_) cheapQueryTarget(target, ids[i_]);')
    elif c.name in CHEAP_QUERY_READS:
        L.append('  if (cheapMaster()) cheapQueryResult(id, pname, params);')
    if c.draw:
        L.append('  {')
        L.append('    DrawCall d_;')
        for k, v in sorted(c.draw.items()):
            if k == 'indices':
                L.append('    d_.indices = %s;' % v)
            elif k == 'countoffset':
                L.append('    d_.count_offset = static_cast<int64_t>(%s);' % v)
            elif k in ('firsts', 'counts', 'basevertices'):
                L.append('    d_.%s = reinterpret_cast<const int32_t*>(%s);' % (k, v))
            elif k == 'multiindices':
                L.append('    d_.multi_indices = %s;' % v)
            elif k == 'indirect':
                L.append('    d_.indirect = true;')
                L.append('    d_.indirect_ptr = %s;' % v)
            else:
                L.append('    d_.%s = static_cast<int64_t>(%s);' % (k, v))
        L.append('    d_.indexed = %s;' % ('true' if 'indices' in c.draw or 'multiindices' in c.draw else 'false'))
        if 'drawcount' in c.draw or 'countoffset' in c.draw:
            L.append('    d_.multi = true;')
        # False: GL refuses the draw for what the shim found (docs/gl-stream.md), nothing
        # to stream.
        L.append('    if (!prepareDraw(d_)) return;')
        L.append('  }')
    life = c.life
    if all(not p.pointer for p in c.params) and not (life and life[0] in ('create', 'createrange')):
        # Scalars only: the body's size is known here, so the wrapper lays it out on the stack
        # and hands it over in one copy (the fields as the Encoder calls below would write them).
        # The record header's 8 bytes come first, left for recordScalars to fill in.
        L.append('  {')
        total = sum(TYPES[p.base][1] for p in c.params)
        L.append('    uint8_t b_[%d];' % (8 + total))
        off = 8
        for p in c.params:
            _, size, w = TYPES[p.base]
            if w in ('f32', 'f64'):
                L.append('    putLe(b_ + %d, %s);' % (off, p.name))
            else:
                L.append('    putLe(b_ + %d, static_cast<uint%d_t>(%s));' % (off, 8 * size, p.name))
            off += size
        L.append('    recordScalars(glcave::gl::k_%s, b_, %d);' % (c.name, off - 8))
        L.append('  }')
        if not isvoid:
            L.append('  return result;')
        L.append('}')
        return
    L.append('  if (Encoder* e = beginCommand(glcave::gl::k_%s)) {' % c.name)
    L.append('    bool ok = true;')
    consumed = set()
    for p in c.params:
        rule = c.rules.get(p.name)
        if rule and rule[0] == 'strings':
            consumed.add(rule[1][1])
    for p in c.params:
        if p.name in consumed:
            continue
        if not p.pointer:
            _, size, w = TYPES[p.base]
            if w == 'u8':
                L.append('    e->u8(static_cast<uint8_t>(%s));' % p.name)
            elif w == 'u16':
                L.append('    e->u16(static_cast<uint16_t>(%s));' % p.name)
            elif w == 'u32':
                L.append('    e->u32(static_cast<uint32_t>(%s));' % p.name)
            elif w == 'u64':
                L.append('    e->u64(static_cast<uint64_t>(%s));' % p.name)
            else:
                L.append('    e->%s(%s);' % (w, p.name))
            continue
        if life and life[0] in ('gen', 'delete') and life[2][1] == p.name:
            L.append('    e->data(%s, glcave::gl::nonNegative(%s) * sizeof(GLuint));' % (p.name, life[2][0]))
            continue
        rule, ra = c.rules[p.name]
        es = elem_size(p)
        if rule in ('vec', 'count'):
            if es is None:
                raise Fail('glgen: %s %s: rule %s needs a typed pointer' % (n, p.name, rule))
            L.append('    e->data(%s, glcave::gl::nonNegative(%s) * %s);' % (p.name, wide(' '.join(ra), c.params), es))
        elif rule == 'bytes':
            L.append('    e->data(%s, glcave::gl::nonNegative(%s));' % (p.name, wide(' '.join(ra), c.params)))
        elif rule == 'unpack':
            L.append('    e->unpack(%s, glcave::gl::nonNegative(%s));' % (p.name, wide(' '.join(ra), c.params)))
        elif rule == 'pixels':
            L.append('    e->pixels(%s, %s, %s);' % (p.name, ', '.join(ra), 'false' if ra[4] == '1' else 'true'))
        elif rule == 'string':
            L.append('    e->string(%s);' % p.name)
        elif rule == 'strings':
            L.append('    e->strings(%s, %s, %s);' % (ra[0], p.name, 'nullptr' if ra[1] == '-' else ra[1]))
        elif rule == 'attrib':
            L.append('    ok = ok && e->attrib(%s, %s);' % (p.name, ra[0]))
        elif rule == 'querybuffer':
            L.append('    ok = ok && e->queryBuffer(%s);' % p.name)
        elif rule == 'indirect':
            L.append('    ok = ok && e->indirectCommands(%s, %s, %s, %s);' % (p.name, ra[0], ra[1], ra[2]))
        elif rule == 'indices':
            L.append('    e->indices(%s, %s, %s);' % (p.name, ra[0], ra[1]))
        elif rule == 'multiindices':
            L.append('    ok = ok && e->multiIndices(%s, %s, %s, %s);' % (p.name, ra[0], ra[1], ra[2]))
    if life and life[0] in ('create', 'createrange'):
        L.append('    e->u32(static_cast<uint32_t>(result));')
    L.append('    e->end(ok);')
    L.append('  }')
    if not isvoid:
        L.append('  return result;')
    L.append('}')


def emit_shim(out, ids, cmds, exts):
    hooks = [n for n in ids if cmds[n].hook]
    H = [HDR, '#pragma once', '#include "gl_model.h"', '', 'namespace glcave::nd {',
         '// Hand-written recorders of the commands semantics.txt marks "hook" (called by the',
         '// generated wrappers, and the wrappers of extension commands standing for them, with',
         '// the real function and the arguments, outside any recursion).']
    for n in hooks:
        c = cmds[n]
        H.append('%s hook_%s(%s real%s);' % (c.ret, n, pfn(c), ''.join(', ' + p.decl() for p in c.params)))
    H += ['}  // namespace glcave::nd', '']
    open(out + '/shim_hooks.h', 'w').write('\n'.join(H))
    L = [HDR, '#include "gl_model.h"', '#include "shim_hooks.h"', '#include "netdriver/recorder.h"',
         '#include "netdriver/gl_sizes.h"', '',
         'using namespace glcave::nd;', '', '#define GLCAVE_EXPORT extern "C" __attribute__((visibility("default")))', '']
    for n in ids:
        wrapper_body(cmds[n], n, L, 'realProc(glcave::gl::k_%s)' % n, 'missingProc(glcave::gl::k_%s)' % n)
        L.append('')
    L.append('// Extension commands standing for commands of the model: recorded as those.')
    for i, (e, t) in enumerate(exts, 1):
        wrapper_body(cmds[t], e, L, 'realExtProc(%d)' % i, 'missingExtProc(%d)' % i)
        L.append('')
    L.append('namespace glcave::nd {')
    L.append('extern void* const kWrappers[glcave::gl::kCommandCount + 1];')
    L.append('void* const kWrappers[glcave::gl::kCommandCount + 1] = {')
    L.append('    nullptr,')
    for n in ids:
        L.append('    reinterpret_cast<void*>(&%s),' % n)
    L += ['};']
    L.append('extern void* const kExtWrappers[glcave::gl::kExtCount + 1];')
    L.append('void* const kExtWrappers[glcave::gl::kExtCount + 1] = {')
    L.append('    nullptr,')
    for e, _ in exts:
        L.append('    reinterpret_cast<void*>(&%s),' % e)
    L += ['};', '}  // namespace glcave::nd', '']
    open(out + '/shim_wrappers.cpp', 'w').write('\n'.join(L))


def emit_decoder(out, ids, cmds):
    L = [HDR, '#include "gl_model.h"', '#include "slave/replayer.h"', '#include "netdriver/gl_sizes.h"', '',
         'namespace glcave::replay {', '',
         'bool Replayer::decodeGl(uint16_t cmd_id_, ByteReader& rd_) {',
         '  switch (cmd_id_) {']
    for n in ids:
        c = cmds[n]
        if c.klass != 'streamed' or c.hook:
            continue
        L.append('    case glcave::gl::k_%s: {' % n)
        life = c.life
        consumed = set()
        for p in c.params:
            rule = c.rules.get(p.name)
            if rule and rule[0] == 'strings':
                consumed.add(rule[1][1])
        call = []
        post = []
        # A size check whose rule names a parameter read later (glMultiDrawArrays' drawcount
        # comes after its arrays) waits until every parameter is read.
        deferred = []
        order = [q.name for q in c.params]
        def later(pname, expr):
            after = set(order[order.index(pname) + 1:])
            return any(w in after for w in re.findall(r'[A-Za-z_][A-Za-z0-9_]*', expr))
        for p in c.params:
            if p.name in consumed:
                call.append('%s_lens.data()' % [q for q in c.params if c.rules.get(q.name, ('', ['', '']))[0] == 'strings'][0].name)
                continue
            if not p.pointer:
                _, size, w = TYPES[p.base]
                L.append('      auto %s = static_cast<%s>(rd_.%s());' % (p.name, p.base, w))
                kind = c.names.get(p.name)
                if kind and not (life and life[0] in ('deleteone', 'deleterange') and life[2][0] == p.name):
                    L.append('      %s = names().map(NameKind::k_%s, %s);' % (p.name, kind, p.name))
                if c.uniform == p.name:
                    prog = 'program' if c.param('program') and c.names.get('program') else 'currentProgram()'
                    L.append('      %s = uniformLocation(%s, %s);' % (p.name, prog, p.name))
                call.append(p.name)
                continue
            if life and life[0] in ('gen', 'delete') and life[2][1] == p.name:
                cnt = life[2][0]
                L.append('      Ptr %s_p = readPtr(rd_, "%s");' % (p.name, p.name))
                L.append('      if (!rd_.ok() || %s < 0 || !%s_p.bytes || %s_p.size != static_cast<size_t>(%s) * 4) return bad(rd_, "%s");' % (cnt, p.name, p.name, cnt, p.name))
                L.append('      auto %s = u32Array(%s_p, static_cast<size_t>(%s));' % (p.name, p.name, cnt))
                if life[0] == 'gen':
                    L.append('      auto* %s_out = scratchU32(static_cast<size_t>(%s));' % (p.name, cnt))
                    call.append('%s_out' % p.name)
                    post.append('      for (GLsizei i_ = 0; i_ < %s; ++i_) names().set(NameKind::k_%s, %s[i_], %s_out[i_]);' % (cnt, life[1], p.name, p.name))
                else:
                    L.append('      auto* %s_out = scratchU32(static_cast<size_t>(%s));' % (p.name, cnt))
                    L.append('      for (GLsizei i_ = 0; i_ < %s; ++i_) %s_out[i_] = names().map(NameKind::k_%s, %s[i_]);' % (cnt, p.name, life[1], p.name))
                    call.append('%s_out' % p.name)
                    post.append('      for (GLsizei i_ = 0; i_ < %s; ++i_) names().erase(NameKind::k_%s, %s[i_]);' % (cnt, life[1], p.name))
                continue
            rule, ra = c.rules[p.name]
            cast = '%s' % p.ctext
            if rule == 'strings':
                L.append('      std::vector<const GLchar*> %s_ptrs;' % p.name)
                L.append('      std::vector<GLint> %s_lens;' % p.name)
                L.append('      if (!rd_.ok() || !readStrings(rd_, %s, %s_ptrs, %s_lens)) return bad(rd_, "%s");' % (ra[0], p.name, p.name, p.name))
                if ra[1] == '-':  # no lengths parameter: GL reads NUL-terminated strings
                    L.append('      std::vector<std::string> %s_own(%s_ptrs.size());' % (p.name, p.name))
                    L.append('      for (size_t i_ = 0; i_ < %s_ptrs.size(); ++i_) %s_ptrs[i_] = %s_own[i_].assign(%s_ptrs[i_], static_cast<size_t>(%s_lens[i_])).c_str();' % ((p.name,) * 5))
                call.append('%s_ptrs.data()' % p.name)
                continue
            L.append('      Ptr %s_p = readPtr(rd_, "%s");' % (p.name, p.name))
            L.append('      if (!rd_.ok()) return bad(rd_, "%s");' % p.name)
            es = elem_size(p)
            if rule in ('vec', 'count'):
                # No buffer form: an offset is malformed, and GL would read through a null.
                checks = [
                    '      if (!%s_p.bytes && (%s_p.data != nullptr || glcave::gl::nonNegative(%s) > 0)) return bad(rd_, "%s (null or offset where GL reads memory)");' % (p.name, p.name, wide(' '.join(ra), c.params), p.name),
                    '      if (%s_p.bytes && %s_p.size != glcave::gl::nonNegative(%s) * %s) return badSize(rd_, "%s", %s_p.size);' % (p.name, p.name, wide(' '.join(ra), c.params), es, p.name, p.name)]
                (deferred if later(p.name, ' '.join(ra)) else L).extend(checks)
            elif rule == 'bytes':
                L.append('      if (!%s_p.bytes && %s_p.data != nullptr) return bad(rd_, "%s (an offset where GL reads memory)");' % (p.name, p.name, p.name))
                L.append('      if (%s_p.bytes && %s_p.size != glcave::gl::nonNegative(%s)) return badSize(rd_, "%s", %s_p.size);' % (p.name, p.name, wide(' '.join(ra), c.params), p.name, p.name))
            elif rule == 'indices':
                L.append('      if (%s_p.bytes && %s_p.size != glcave::gl::nonNegative(%s) * glcave::gl::typeBytes(%s)) return badSize(rd_, "%s", %s_p.size);' % (p.name, p.name, ra[0], ra[1], p.name, p.name))
            elif rule == 'string':
                L.append('      if (!%s_p.bytes || %s_p.size == 0 || static_cast<const char*>(%s_p.data)[%s_p.size - 1] != 0) return bad(rd_, "%s (not a NUL-terminated string)");' % (p.name, p.name, p.name, p.name, p.name))
            elif rule == 'pixels':
                L.append('      if (%s_p.bytes && %s_p.size < pixelBytes(%s)) return badSize(rd_, "%s", %s_p.size);' % (p.name, p.name, ', '.join(ra) + (', false' if ra[4] == '1' else ', true'), p.name, p.name))
            elif rule == 'attrib':
                L.append('      if (%s_p.bytes) return bad(rd_, "%s (client memory is not carried yet)");' % (p.name, p.name))
                L.append('      if (!attribOffset(rd_, %s_p, %s, "%s")) return false;' % (p.name, ra[0], p.name))
            elif rule == 'querybuffer':
                L.append('      if (!queryBufferOffset(rd_, %s_p, "%s")) return false;' % (p.name, p.name))
            elif rule == 'indirect':
                # An indirect draw's commands (docs/gl-stream.md): an offset into the bound
                # GL_DRAW_INDIRECT_BUFFER, or the commands' bytes, checked against drawcount and
                # stride once every parameter is read.
                L.append('      const void* %s_v = nullptr;' % p.name)
                deferred.append('      if (!indirectCommands(rd_, %s_p, %s, %s, %s, &%s_v)) return false;' % (p.name, ra[0], ra[1], ra[2], p.name))
                call.append('%s_v' % p.name)
                continue
            elif rule == 'multiindices':
                # drawcount index pointers (docs/gl-stream.md): checked against the counts once
                # every parameter is read, after the counts' own size check.
                L.append('      const void* const* %s_v = nullptr;' % p.name)
                deferred.append('      if (!multiIndices(rd_, %s_p, static_cast<const GLsizei*>(%s_p.data), %s, %s, &%s_v)) return false;' % (p.name, ra[0], ra[1], ra[2], p.name))
                call.append('%s_v' % p.name)
                continue
            call.append('static_cast<%s>(const_cast<void*>(%s_p.data))' % (cast, p.name))
        if life and life[0] in ('create', 'createrange'):
            L.append('      auto master_name_ = rd_.u32();')
        L.append('      if (!rd_.ok()) return bad(rd_, "parameters");')
        # imagename: a texture or a renderbuffer name by its target, read after it.
        for pn, tn in c.imagenames.items():
            L.append('      %s = names().map(%s == 0x8D41u ? NameKind::k_renderbuffer : NameKind::k_texture, %s);' % (pn, tn, pn))
        L.extend(deferred)
        L.append('      if (rd_.remaining() != 0) return bad(rd_, "bytes left over");')
        L.append('      auto fn_ = reinterpret_cast<%s>(proc(cmd_id_));' % pfn(c))
        L.append('      if (!fn_) return missing(cmd_id_);')
        if life and life[0] == 'create':
            L.append('      names().set(NameKind::k_%s, master_name_, fn_(%s));' % (life[1], ', '.join(call)))
        elif life and life[0] == 'createrange':
            rg = life[2][0]
            # A range past kMaxNameRange is refused as malformed (no program asks for that
            # many names at once); GL's own failure (0) maps nothing.
            L.insert(len(L) - 2, '      if (%s < 0 || %s > kMaxNameRange) return bad(rd_, "%s (name range)");' % (rg, rg, rg))
            L.append('      GLuint base_ = fn_(%s);' % ', '.join(call))
            L.append('      if (base_ != 0 && master_name_ != 0)')
            L.append('        for (GLsizei i_ = 0; i_ < %s; ++i_) names().set(NameKind::k_%s, master_name_ + static_cast<GLuint>(i_), base_ + static_cast<GLuint>(i_));' % (rg, life[1]))
        elif life and life[0] in ('deleteone', 'deleterange'):
            first = life[2][0]
            L.append('      GLuint master_first_ = %s;' % first)
            L.append('      %s = names().map(NameKind::k_%s, %s);' % (first, life[1], first))
            L.append('      fn_(%s);' % ', '.join(call))
            if life[0] == 'deleteone':
                L.append('      names().erase(NameKind::k_%s, master_first_);' % life[1])
            else:
                L.append('      names().eraseRange(NameKind::k_%s, master_first_, %s);' % (life[1], life[2][1]))
        else:
            L.append('      fn_(%s);' % ', '.join(call))
        for param, method in c.notes:
            L.append('      %s(%s);' % (method, param))
        L += post
        L.append('      return true;')
        L.append('    }')
    L += ['    default:', '      return unknown(cmd_id_);', '  }', '}', '', '}  // namespace glcave::replay', '']
    open(out + '/replay_decode.cpp', 'w').write('\n'.join(L))


def emit_coverage(path, ids, cmds, exts, left):
    by = {'streamed': [], 'local': [], 'unsupported': []}
    for n in ids:
        by[cmds[n].klass].append(n)
    L = ['# GL coverage of the glcave stream', '',
         'Generated by `netdriver/gen/glgen.py` from Debian\'s Khronos `gl.xml` and',
         '`netdriver/gen/semantics.txt` at every build; do not edit. Commands: every command that a',
         'GL 1.0–4.6 (core and compatibility) or GLES 2.0–3.2 feature of `gl.xml` requires.', '',
         '- **streamed**: recorded by the shim and replayed by the slave',
         '- **local**: runs on the master only (queries, readbacks, master-only state)',
         '- **unsupported**: runs on the master, not streamed; the shim logs it once by name', '',
         '| class | commands |', '|---|---|']
    for k in ('streamed', 'local', 'unsupported'):
        L.append('| %s | %d |' % (k, len(by[k])))
    L.append('| total | %d |' % len(ids))
    for k in ('streamed', 'local', 'unsupported'):
        L += ['', '## %s (%d)' % (k, len(by[k])), '']
        if k == 'unsupported':
            L += ['| command | why | in |', '|---|---|---|']
            for n in by[k]:
                v = cmds[n].versions
                L.append('| `%s` | %s | %s |' % (n, cmds[n].reason, v[0] if v else ''))
        else:
            L.append(', '.join('`%s`' % n for n in by[k]))
    hooks = [n for n in ids if cmds[n].hook]
    L += ['', '## hand-written hooks (%d, counted as streamed)' % len(hooks), '',
          'Recorded by netdriver/buffer_maps.cpp, not by a generated encoder: the writes through a',
          'mapping travel as BufferWrite records (docs/gl-stream.md).', '',
          ', '.join('`%s`' % n for n in hooks)]
    L += ['', '## extension commands (%d)' % len(exts), '',
          'Extension commands that stand for a command above (gl.xml `alias`, or an `alias` line of',
          'semantics.txt): the shim exports a wrapper that calls the real extension function and records',
          'the call as its command, so it is streamed, local or unsupported as that one is.', '',
          ', '.join('`%s`→`%s`' % (e, t) for e, t in exts)]
    if left:
        L += ['', '### aliases left out (%d)' % len(left), '',
              ', '.join('`%s` (%s)' % (n, left[n]) for n in sorted(left))]
    L.append('')
    open(path, 'w').write('\n'.join(L))
    return {k: len(v) for k, v in by.items()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--registry', required=True)
    ap.add_argument('--semantics', required=True)
    ap.add_argument('--out', required=True)
    ap.add_argument('--coverage')
    a = ap.parse_args()
    try:
        allc, cmds = load(a.registry)
        local, unsup, explicit, errors = parse_semantics(a.semantics, allc, cmds)
        if errors:
            for e in errors:
                print('glgen: ' + e, file=sys.stderr)
            return 1
        classify(cmds, local, unsup)
        bad = sorted(n for n, c in cmds.items() if c.raster and c.klass != 'streamed')
        if bad:
            # A skipped call that is not streamed would be lost on every wall.
            print('glgen: raster commands must be streamed: %s is %s' %
                  (bad[0], cmds[bad[0]].klass), file=sys.stderr)
            return 1
        ids = sorted(cmds)
        ext_map, left = extensions(allc, cmds, explicit)
        exts = sorted(ext_map.items())
        emit_model(a.out, ids, cmds, model_hash(ids), exts)
        emit_shim(a.out, ids, cmds, exts)
        emit_decoder(a.out, ids, cmds)
        if a.coverage:
            counts = emit_coverage(a.coverage, ids, cmds, exts, left)
            print('glgen: %d commands: %d streamed, %d local, %d unsupported; %d extension commands '
                  'recorded as one of them' % (len(ids), counts['streamed'], counts['local'],
                                               counts['unsupported'], len(exts)))
    except Fail as e:
        print(str(e), file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
