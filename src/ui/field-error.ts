/** An error beside its field: the text next to it, the field marked invalid and described by it. DOM only. */
export function setFieldError(field: HTMLInputElement, error: HTMLElement, message: string | null): void {
  error.textContent = message ?? '';
  if (message) field.setAttribute('aria-invalid', 'true');
  else field.removeAttribute('aria-invalid');
  // The error is part of the field's description (with whatever else describes it), so a screen reader reads it with the field.
  const ids = new Set((field.getAttribute('aria-describedby') ?? '').split(/\s+/).filter(Boolean));
  ids.add(error.id);
  field.setAttribute('aria-describedby', [...ids].join(' '));
}
