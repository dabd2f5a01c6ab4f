const WRAP = { repeat: THREE.RepeatWrapping, clamp: THREE.ClampToEdgeWrapping, mirror: THREE.MirroredRepeatWrapping };

function uniformValue(type, v) {
  if (type === 'vec2') return new THREE.Vector2(...v);
  if (type === 'vec3') return new THREE.Vector3(...v);
  if (type === 'vec4') return new THREE.Vector4(...v);
  return v;
}

// One sampler's texture, as the manifest states it: images flipped so that row 0 is v = 0, no colour decoding,
// mipmapped and filtered for images; baked data as float textures read with texelFetch (one level, nearest).
// An image's sampling, as the manifest states it: no colour decoding, mipmapped, its wrap.
function asImage(tex, s) {
  tex.colorSpace = THREE.NoColorSpace;  // sampled as stored, like every texture of a Relief material
  tex.wrapS = tex.wrapT = WRAP[s.wrap] ?? THREE.RepeatWrapping;
  tex.minFilter = THREE.LinearMipmapLinearFilter;
  tex.magFilter = THREE.LinearFilter;
  tex.generateMipmaps = true;
  tex.needsUpdate = true;
  return tex;
}

async function loadSampler(s, baseUrl) {
  const url = new URL(s.file, baseUrl).href;
  if (s.format.file === 'openexr' && !s.baked)  // a float image: EXRLoader (it flips the rows itself)
    return asImage(await new EXRLoader().setDataType(THREE.FloatType).loadAsync(url), s);
  if (s.baked) {
    const loader = new EXRLoader().setDataType(THREE.FloatType);
    const exr = await loader.loadAsync(url);
    // EXRLoader returns RGBA floats (Y expanded), rows bottom-up (row 0 = the file's last row): the package's order.
    const w = exr.image.width, h = exr.image.height;
    const src = exr.image.data;
    let tex;
    if (s.type === 'sampler3D') {
      const layers = s.baked.layers;
      tex = new THREE.Data3DTexture(src, w, h / layers, layers);
    } else {
      tex = new THREE.DataTexture(src, w, h);
    }
    tex.format = exr.format ?? THREE.RGBAFormat;
    tex.type = THREE.FloatType;
    tex.minFilter = tex.magFilter = THREE.NearestFilter;
    tex.generateMipmaps = false;
    tex.wrapS = tex.wrapT = tex.wrapR = THREE.ClampToEdgeWrapping;
    tex.flipY = false;
    tex.unpackAlignment = 1;
    tex.colorSpace = THREE.NoColorSpace;
    tex.needsUpdate = true;
    return tex;
  }
  const tex = await new THREE.TextureLoader().loadAsync(url);
  tex.flipY = true;
  return asImage(tex, s);
}

// The material. baseUrl: the package folder (default: the folder above this module).
export async function createMaterial({ baseUrl = new URL('../', import.meta.url) } = {}) {
  const uniforms = {
    u_model: { value: new THREE.Matrix4() },
    u_view_proj: { value: new THREE.Matrix4() },
    u_normal_matrix: { value: new THREE.Matrix3() },
    u_camera_pos: { value: new THREE.Vector3() },
    u_light_dir: { value: new THREE.Vector3(0, 0, 1) },
    u_world_per_uv: { value: 1.0 },
  };
  for (const u of manifest.uniforms) uniforms[u.name] = { value: uniformValue(u.type, u.value) };
  const textures = await Promise.all(manifest.samplers.map((s) => loadSampler(s, baseUrl)));
  manifest.samplers.forEach((s, i) => { uniforms[s.name] = { value: textures[i] }; });
  return new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3, vertexShader, fragmentShader, uniforms,
    side: THREE.FrontSide, depthTest: true, depthWrite: true, transparent: false,
  });
}

// The attributes under the shaders' names (a_position, a_normal, a_uv, a_tangent); tangents computed when missing.
export function prepareGeometry(geometry) {
  if (!geometry.getAttribute('tangent') && geometry.index) geometry.computeTangents();
  const names = { position: 'a_position', normal: 'a_normal', uv: 'a_uv', tangent: 'a_tangent' };
  for (const [from, to] of Object.entries(names)) {
    const a = geometry.getAttribute(from);
    if (a && !geometry.getAttribute(to)) geometry.setAttribute(to, a);
  }
  return geometry;
}

// Sets the scene uniforms before each draw of `mesh`: model and normal matrices, the camera's view-projection and
// position, the direction toward the light (world space), world units per uv unit.
export function attach(mesh, { lightDir = new THREE.Vector3(0, 0, 1), worldPerUv = 1.0 } = {}) {
  mesh.onBeforeRender = (renderer, scene, camera) => {
    const u = mesh.material.uniforms;
    u.u_model.value.copy(mesh.matrixWorld);
    u.u_normal_matrix.value.getNormalMatrix(mesh.matrixWorld);
    u.u_view_proj.value.multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
    camera.getWorldPosition(u.u_camera_pos.value);
    u.u_light_dir.value.copy(lightDir).normalize();
    u.u_world_per_uv.value = worldPerUv;
  };
  return mesh;
}
